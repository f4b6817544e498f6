// A frame's results: strand_frame_result_* of strand.h. The port images are
// the pipeline's read-back images, owned by the handle.
#include "boundary.hpp"
#include "handles.hpp"

namespace strand::capi {
namespace {

strand_port_image toC(const std::string& name, const Image& image) {
  strand_port_image p{};
  p.name = name.c_str();
  p.data = image.data();
  p.width = image.width();
  p.height = image.height();
  p.channels = image.channels();
  p.stride_bytes = static_cast<std::size_t>(image.width()) * image.channels() * sizeof(float);
  return p;
}

}  // namespace
}  // namespace strand::capi

using namespace strand::capi;

extern "C" {

strand_status strand_frame_result_frame_id(const strand_frame_result* result, uint64_t* frame_id) {
  return guarded([&] {
    const strand_frame_result& r = frameResults().get(result);
    requireOutput(frame_id, "frame_id");
    *frame_id = r.result.frame;
  });
}

strand_status strand_frame_result_latency_ms(const strand_frame_result* result, double* ms) {
  return guarded([&] {
    const strand_frame_result& r = frameResults().get(result);
    requireOutput(ms, "ms");
    *ms = r.result.latencyMs;
  });
}

strand_status strand_frame_result_port_count(const strand_frame_result* result, size_t* count) {
  return guarded([&] {
    const strand_frame_result& r = frameResults().get(result);
    requireOutput(count, "count");
    *count = r.ports.size();
  });
}

strand_status strand_frame_result_port(const strand_frame_result* result, size_t index,
                                       strand_port_image* port) {
  return guarded([&] {
    const strand_frame_result& r = frameResults().get(result);
    requireOutput(port, "port");
    if (index >= r.ports.size()) {
      throw strand::Error(strand::ErrorCode::InvalidArgument, "frame result",
                          "port index " + std::to_string(index) + " is out of range (" +
                              std::to_string(r.ports.size()) + " read-back ports)");
    }
    *port = toC(*r.ports[index].first, *r.ports[index].second);
  });
}

strand_status strand_frame_result_find_port(const strand_frame_result* result, const char* name,
                                            strand_port_image* port) {
  return guarded([&] {
    const strand_frame_result& r = frameResults().get(result);
    requireOutput(name, "name");
    requireOutput(port, "port");
    for (const auto& [n, image] : r.ports) {
      if (*n == name) {
        *port = toC(*n, *image);
        return;
      }
    }
    throw strand::Error(strand::ErrorCode::InvalidArgument, "frame result",
                        std::string("port '") + name + "' was not read back (name it in options.readback)");
  });
}

strand_status strand_frame_result_stage_count(const strand_frame_result* result, size_t* count) {
  return guarded([&] {
    const strand_frame_result& r = frameResults().get(result);
    requireOutput(count, "count");
    *count = r.result.stageTimes.size();
  });
}

strand_status strand_frame_result_stage_time(const strand_frame_result* result, size_t index,
                                             const char** label, double* ms) {
  return guarded([&] {
    const strand_frame_result& r = frameResults().get(result);
    if (index >= r.result.stageTimes.size()) {
      throw strand::Error(strand::ErrorCode::InvalidArgument, "frame result",
                          "stage index " + std::to_string(index) + " is out of range (" +
                              std::to_string(r.result.stageTimes.size()) + " stages)");
    }
    if (label) *label = r.result.stageTimes[index].label.c_str();
    if (ms) *ms = r.result.stageTimes[index].ms;
  });
}

strand_status strand_frame_result_destroy(strand_frame_result* result) {
  if (!result) return guarded([] {});
  return guarded([&] { frameResults().release(result); });
}

}  // extern "C"
