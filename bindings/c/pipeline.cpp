// Pipelines over frames: strand_pipeline_* of strand.h, a thin layer over
// strand::Pipeline. Frames go in as views of the caller's memory; results
// come out as the pipeline's own read-back images, moved into the result
// handle (no copy).
#include <map>
#include <string>

#include "boundary.hpp"
#include "copy_text.hpp"
#include "handles.hpp"
#include "image_view.hpp"

namespace strand::capi {
namespace {

std::vector<std::string> portNames(const char* const* names, std::uint32_t count, const char* field) {
  if (count > STRAND_MAX_PORTS) {
    throw Error(ErrorCode::InvalidArgument, "pipeline",
                std::string(field) + "_count must be at most " + std::to_string(STRAND_MAX_PORTS) + ", got " +
                    std::to_string(count));
  }
  std::vector<std::string> out;
  for (std::uint32_t i = 0; i < count; ++i) {
    if (!names[i] || !*names[i]) {
      throw Error(ErrorCode::InvalidArgument, "pipeline",
                  std::string(field) + "[" + std::to_string(i) + "] is NULL or empty");
    }
    out.emplace_back(names[i]);
  }
  return out;
}

}  // namespace
}  // namespace strand::capi

using namespace strand::capi;

extern "C" {

strand_pipeline_options strand_pipeline_options_default(void) {
  const strand::PipelineOptions e;
  strand_pipeline_options o{};
  o.struct_size = sizeof(o);
  o.frames_in_flight = e.framesInFlight;
  o.warmup_frames = e.warmupFrames;
  o.inputs[0] = "image";
  o.input_count = 1;
  return o;
}

strand_status strand_pipeline_create(strand_device* device, const strand_pipeline_options* options,
                                     strand_pipeline** pipeline) {
  return guarded([&] {
    const strand_device& d = devices().get(device);
    requireOutput(options, "options");
    requireStructSize(options->struct_size, sizeof(strand_pipeline_options), "strand_pipeline_options");
    requireOutput(pipeline, "pipeline");
    auto handle = std::make_unique<strand_pipeline>();
    handle->inputs = portNames(options->inputs, options->input_count, "inputs");
    strand::PipelineOptions opts;
    opts.inputs.clear();
    for (const auto& name : handle->inputs) opts.inputs.push_back({name, 1});
    opts.framesInFlight = options->frames_in_flight;
    opts.warmupFrames = options->warmup_frames;
    opts.readback = portNames(options->readback, options->readback_count, "readback");
    handle->backend = d.backend;
    handle->pipeline = std::make_unique<strand::Pipeline>(*handle->backend, options->width, options->height,
                                                          std::move(opts));
    *pipeline = pipelines().adopt(std::move(handle));
  });
}

strand_status strand_pipeline_add_stage(strand_pipeline* pipeline, strand_stage* stage) {
  return guarded([&] {
    // The stage is taken first, so that it is owned (and freed) even when
    // the pipeline handle is bad.
    std::unique_ptr<strand_stage> s = stages().release(stage);
    strand_pipeline& p = pipelines().get(pipeline);
    p.pipeline->add(std::move(s->stage));
  });
}

strand_status strand_pipeline_submit(strand_pipeline* pipeline, const strand_image_view* frame,
                                     uint64_t* frame_id) {
  return guarded([&] {
    strand_pipeline& p = pipelines().get(pipeline);
    requireOutput(frame, "frame");
    requireOutput(frame_id, "frame_id");
    *frame_id = p.pipeline->submit(toEngine(*frame));
  });
}

strand_status strand_pipeline_submit_ports(strand_pipeline* pipeline, const char* const* names,
                                           const strand_image_view* frames, size_t count,
                                           uint64_t* frame_id) {
  return guarded([&] {
    strand_pipeline& p = pipelines().get(pipeline);
    requireOutput(names, "names");
    requireOutput(frames, "frames");
    requireOutput(frame_id, "frame_id");
    std::map<std::string, strand::Image> inputs;
    for (size_t i = 0; i < count; ++i) {
      if (!names[i]) {
        throw strand::Error(strand::ErrorCode::InvalidArgument, "pipeline",
                            "names[" + std::to_string(i) + "] is NULL");
      }
      const std::string what = std::string("pipeline input '") + names[i] + "'";
      if (!inputs.emplace(names[i], strand::toGreyImage(toEngine(frames[i]), what)).second) {
        throw strand::Error(strand::ErrorCode::InvalidArgument, "pipeline", what + " is given twice");
      }
    }
    *frame_id = p.pipeline->submit(inputs);
  });
}

strand_status strand_pipeline_ready(strand_pipeline* pipeline, uint64_t frame_id, int* ready) {
  return guarded([&] {
    strand_pipeline& p = pipelines().get(pipeline);
    requireOutput(ready, "ready");
    *ready = p.pipeline->ready(frame_id) ? 1 : 0;
  });
}

strand_status strand_pipeline_wait(strand_pipeline* pipeline, uint64_t frame_id,
                                   strand_frame_result** result) {
  return guarded([&] {
    strand_pipeline& p = pipelines().get(pipeline);
    requireOutput(result, "result");
    auto handle = std::make_unique<strand_frame_result>();
    handle->result = p.pipeline->wait(frame_id);
    for (const auto& [name, image] : handle->result.outputs) handle->ports.emplace_back(&name, &image);
    *result = frameResults().adopt(std::move(handle));
  });
}

strand_status strand_pipeline_latency_count(const strand_pipeline* pipeline, size_t* count) {
  return guarded([&] {
    const strand_pipeline& p = pipelines().get(pipeline);
    requireOutput(count, "count");
    *count = p.pipeline->latency().size();
  });
}

strand_status strand_pipeline_latency(const strand_pipeline* pipeline, size_t index,
                                      strand_latency_stats* stats) {
  return guarded([&] {
    const strand_pipeline& p = pipelines().get(pipeline);
    requireOutput(stats, "stats");
    const auto all = p.pipeline->latency();
    if (index >= all.size()) {
      throw strand::Error(strand::ErrorCode::InvalidArgument, "pipeline",
                          "latency index " + std::to_string(index) + " is out of range (" +
                              std::to_string(all.size()) + " entries)");
    }
    strand_latency_stats s{};
    copyText(s.path, all[index].path);
    s.frames = all[index].frames;
    s.median_ms = all[index].medianMs;
    s.p90_ms = all[index].p90Ms;
    s.max_ms = all[index].maxMs;
    *stats = s;
  });
}

strand_status strand_pipeline_destroy(strand_pipeline* pipeline) {
  if (!pipeline) return guarded([] {});
  return guarded([&] { pipelines().release(pipeline); });
}

}  // extern "C"
