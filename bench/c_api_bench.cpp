// strand_c_api_bench: what the C API (strand.h) costs over the C++
// strand::Pipeline on the same frames (issue 11, section 6). Both run a
// Frangi pipeline (one scale, sigma 2, "vesselness" read back) over the same
// 8-bit frames through an image view, keeping two frames in flight. Rounds
// alternate C and C++, each going first in turn, so that load on a shared
// machine hits both alike. Prints JSON: frames/s of each, the throughput
// overhead of C, the latency it adds (median submit-to-ready) and the
// process CPU time per frame of each.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdint>
#include <ctime>
#include <iostream>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "plain_bench_inputs.hpp"
#include "strand.h"
#include "strand/device.hpp"
#include "strand/error.hpp"
#include "strand/frangi.hpp"
#include "strand/pipeline.hpp"

namespace {

using Json = nlohmann::ordered_json;
using Clock = std::chrono::steady_clock;

void check(strand_status status, const char* what) {
  if (status != STRAND_OK) {
    throw std::runtime_error(std::string(what) + ": " + strand_status_string(status) + ": " +
                             strand_last_error());
  }
}

struct Frames {
  int width = 0, height = 0;
  std::vector<std::vector<std::uint8_t>> data;  // tightly packed 8-bit grey
};

// A few different scenes of thin lines over noise, as 8-bit frames.
Frames makeFrames(int width, int height, int count) {
  Frames f{width, height, {}};
  for (int i = 0; i < count; ++i) {
    const strand::Image scene = strand::bench::PlainBenchInputs(11 + i).scene(width, height);
    std::vector<std::uint8_t> bytes(scene.pixelCount());
    for (std::size_t p = 0; p < bytes.size(); ++p) {
      bytes[p] = static_cast<std::uint8_t>(std::lround(scene.data()[p] * 255.0f));
    }
    f.data.push_back(std::move(bytes));
  }
  return f;
}

// CPU time of the whole process (every thread: the cpu backend's workers,
// lavapipe's and PoCL's), in ms. Less sensitive than wall time to other
// programs sharing the machine.
double processCpuMs() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

struct Round {
  double fps = 0.0;
  double cpuMsPerFrame = 0.0;
  double medianLatencyMs = 0.0;
  double checksum = 0.0;  // a central pixel of each frame, so the result is used
};

double medianOf(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

// The C++ pipeline directly.
Round runCpp(strand::Backend& backend, const Frames& frames, int count) {
  strand::PipelineOptions options;
  options.readback = {"vesselness"};
  options.framesInFlight = 2;
  options.warmupFrames = 2;
  strand::Pipeline pipeline(backend, frames.width, frames.height, options);
  pipeline.add(strand::makeFrangiStage(strand::FrangiParams{}));
  const auto view = [&](int t) {
    strand::ImageView v;
    v.data = frames.data[t % frames.data.size()].data();
    v.width = frames.width;
    v.height = frames.height;
    v.type = strand::PixelType::U8;
    v.layout = strand::PixelLayout::Grey;
    return v;
  };
  Round r;
  std::vector<double> latency;
  const auto start = Clock::now();
  const double cpuStart = processCpuMs();
  std::uint64_t pending = pipeline.submit(view(0));
  for (int t = 0; t < count; ++t) {
    std::uint64_t next = 0;
    if (t + 1 < count) next = pipeline.submit(view(t + 1));
    const strand::FrameResult result = pipeline.wait(pending);
    r.checksum += result.outputs.at("vesselness").data()[frames.data[0].size() / 2 + frames.width / 2];
    if (t >= options.warmupFrames) latency.push_back(result.latencyMs);
    pending = next;
  }
  r.fps = count / std::chrono::duration<double>(Clock::now() - start).count();
  r.cpuMsPerFrame = (processCpuMs() - cpuStart) / count;
  r.medianLatencyMs = medianOf(latency);
  return r;
}

// The same through strand.h.
Round runC(strand_device* device, const Frames& frames, int count) {
  strand_pipeline_options options = strand_pipeline_options_default();
  options.width = frames.width;
  options.height = frames.height;
  options.frames_in_flight = 2;
  options.warmup_frames = 2;
  options.readback[0] = "vesselness";
  options.readback_count = 1;
  strand_pipeline* pipeline = nullptr;
  check(strand_pipeline_create(device, &options, &pipeline), "strand_pipeline_create");
  Round r;
  try {
    const strand_frangi_params params = strand_frangi_params_default();
    strand_stage* stage = nullptr;
    check(strand_stage_create_frangi(&params, &stage), "strand_stage_create_frangi");
    check(strand_pipeline_add_stage(pipeline, stage), "strand_pipeline_add_stage");
    const auto view = [&](int t) {
      strand_image_view v{};
      v.data = frames.data[t % frames.data.size()].data();
      v.width = frames.width;
      v.height = frames.height;
      v.type = STRAND_PIXEL_U8;
      v.layout = STRAND_LAYOUT_GREY;
      return v;
    };
    std::vector<double> latency;
    const auto start = Clock::now();
    const double cpuStart = processCpuMs();
    strand_image_view v = view(0);
    std::uint64_t pending = 0;
    check(strand_pipeline_submit(pipeline, &v, &pending), "strand_pipeline_submit");
    for (int t = 0; t < count; ++t) {
      std::uint64_t next = 0;
      if (t + 1 < count) {
        v = view(t + 1);
        check(strand_pipeline_submit(pipeline, &v, &next), "strand_pipeline_submit");
      }
      strand_frame_result* result = nullptr;
      check(strand_pipeline_wait(pipeline, pending, &result), "strand_pipeline_wait");
      strand_port_image port{};
      double ms = 0.0;
      check(strand_frame_result_find_port(result, "vesselness", &port), "strand_frame_result_find_port");
      check(strand_frame_result_latency_ms(result, &ms), "strand_frame_result_latency_ms");
      r.checksum += port.data[frames.data[0].size() / 2 + frames.width / 2];
      if (t >= options.warmup_frames) latency.push_back(ms);
      check(strand_frame_result_destroy(result), "strand_frame_result_destroy");
      pending = next;
    }
    r.fps = count / std::chrono::duration<double>(Clock::now() - start).count();
    r.cpuMsPerFrame = (processCpuMs() - cpuStart) / count;
    r.medianLatencyMs = medianOf(latency);
  } catch (...) {
    strand_pipeline_destroy(pipeline);
    throw;
  }
  check(strand_pipeline_destroy(pipeline), "strand_pipeline_destroy");
  return r;
}

// The fixed cost of one strand.h call: the exception guard, the last-error
// reset and the live-handle lookup, on a call that does nothing else.
double nsPerCall() {
  const strand_frangi_params params = strand_frangi_params_default();
  strand_stage* stage = nullptr;
  check(strand_stage_create_frangi(&params, &stage), "strand_stage_create_frangi");
  constexpr int kCalls = 200000;
  std::vector<double> runs;
  const char* name = nullptr;
  for (int run = 0; run < 5; ++run) {
    const auto start = Clock::now();
    for (int i = 0; i < kCalls; ++i) {
      if (strand_stage_name(stage, &name) != STRAND_OK) throw std::runtime_error(strand_last_error());
    }
    runs.push_back(std::chrono::duration<double, std::nano>(Clock::now() - start).count() / kCalls);
  }
  check(strand_stage_destroy(stage), "strand_stage_destroy");
  return medianOf(runs);
}

strand_backend_kind cKind(strand::BackendKind kind) {
  switch (kind) {
    case strand::BackendKind::Cpu:
      return STRAND_BACKEND_CPU;
    case strand::BackendKind::Vulkan:
      return STRAND_BACKEND_VULKAN;
    case strand::BackendKind::OpenCL:
      return STRAND_BACKEND_OPENCL;
  }
  return STRAND_BACKEND_CPU;
}

Json benchBackend(strand::BackendKind kind, const Frames& frames, int count, int rounds) {
  strand::DeviceRequest request;
  request.backend = strand::toString(kind);
  auto backend = strand::createBackend(request);
  strand_device* device = nullptr;
  check(strand_device_create(cKind(kind), 0, &device), "strand_device_create");
  std::vector<double> cFps, cppFps, cLatency, cppLatency, overhead, cCpu, cppCpu, cpuOverhead;
  try {
    // One untimed pass each: shader compilation and first allocations.
    runCpp(*backend, frames, 3);
    runC(device, frames, 3);
    for (int i = 0; i < rounds; ++i) {
      // Which goes first alternates, so that neither always runs warm.
      Round cpp, c;
      if (i % 2 == 0) {
        cpp = runCpp(*backend, frames, count);
        c = runC(device, frames, count);
      } else {
        c = runC(device, frames, count);
        cpp = runCpp(*backend, frames, count);
      }
      if (c.checksum != cpp.checksum) throw std::runtime_error("the C and C++ results differ");
      cppFps.push_back(cpp.fps);
      cFps.push_back(c.fps);
      overhead.push_back(100.0 * (cpp.fps - c.fps) / cpp.fps);
      cppCpu.push_back(cpp.cpuMsPerFrame);
      cCpu.push_back(c.cpuMsPerFrame);
      cpuOverhead.push_back(100.0 * (c.cpuMsPerFrame - cpp.cpuMsPerFrame) / cpp.cpuMsPerFrame);
      cppLatency.push_back(cpp.medianLatencyMs);
      cLatency.push_back(c.medianLatencyMs);
    }
  } catch (...) {
    strand_device_destroy(device);
    throw;
  }
  check(strand_device_destroy(device), "strand_device_destroy");
  const double cpp = medianOf(cppFps), c = medianOf(cFps);
  return Json{{"backend", strand::toString(kind)},
              {"device", backend->info().name},
              {"cpp_fps", cpp},
              {"c_fps", c},
              // The median of each round's (C++ - C) / C++, rounds being pairs.
              {"c_throughput_overhead_percent", medianOf(overhead)},
              {"cpp_median_latency_ms", medianOf(cppLatency)},
              {"c_median_latency_ms", medianOf(cLatency)},
              {"c_added_latency_ms", medianOf(cLatency) - medianOf(cppLatency)},
              {"cpp_cpu_ms_per_frame", medianOf(cppCpu)},
              {"c_cpu_ms_per_frame", medianOf(cCpu)},
              // The median of each round's (C - C++) / C++ process CPU time.
              {"c_cpu_overhead_percent", medianOf(cpuOverhead)},
              {"cpp_fps_rounds", cppFps},
              {"c_fps_rounds", cFps}};
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"strand_c_api_bench: the C API's overhead over the C++ Pipeline (Frangi, 8-bit frames)"};
  std::vector<std::string> backends{"cpu"};
  int width = 640, height = 480, frames = 60, rounds = 5;
  app.add_option("--backend", backends, "cpu, vulkan, opencl (several allowed); absent backends are skipped");
  app.add_option("--width", width, "frame width")->check(CLI::Range(32, 8192));
  app.add_option("--height", height, "frame height")->check(CLI::Range(32, 8192));
  app.add_option("--frames", frames, "frames per round")->check(CLI::Range(4, 100000));
  app.add_option("--rounds", rounds, "alternating C++ / C rounds; the medians are reported")
      ->check(CLI::Range(1, 1000));
  CLI11_PARSE(app, argc, argv);
  try {
    const Frames input = makeFrames(width, height, 4);
    Json out{{"bench", "c_api"},
             {"stage", "frangi sigma 2, vesselness read back, 2 frames in flight"},
             {"width", width},
             {"height", height},
             {"frames_per_round", frames},
             {"rounds", rounds},
             // Each frame makes 5 such calls (submit, wait, find_port,
             // latency_ms, destroy) besides the work they forward.
             {"c_call_overhead_ns", nsPerCall()},
             {"results", Json::array()}};
    for (const auto& name : backends) {
      const strand::BackendKind kind = strand::parseBackendKind(name);
      std::string why;
      if (strand::enumerateDevices(kind, &why).empty()) {
        out["results"].push_back(Json{{"backend", name}, {"skipped", why}});
        continue;
      }
      out["results"].push_back(benchBackend(kind, input, frames, rounds));
    }
    std::cout << out.dump(2) << "\n";
  } catch (const std::exception& e) {
    std::cerr << "strand_c_api_bench: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
