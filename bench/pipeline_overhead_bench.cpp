// strand_pipeline_overhead_bench: the C++ side of the embedding-overhead
// benchmarks (bench/python_overhead.py). It runs the frames of a raw float32
// file through a Pipeline (Frangi, optionally the directional blur) with
// frames in flight, exactly as an embedding caller does: submit(ImageView)
// on the caller's buffer, wait() for the oldest frame once `depth` are
// pending. It prints one JSON object: frames/s over the timed frames and the
// latency from submit() to wait() returning, per frame.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <deque>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <vector>

#include "strand/device.hpp"
#include "strand/directional_blur.hpp"
#include "strand/error.hpp"
#include "strand/frangi.hpp"
#include "strand/image_view.hpp"
#include "strand/pipeline.hpp"

namespace {

using Clock = std::chrono::steady_clock;

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(q * static_cast<double>(v.size())))];
}

}  // namespace

int main(int argc, char** argv) {
  std::string framesPath, backend = "cpu";
  int width = 640, height = 480, count = 60, warmup = 5, depth = 2;
  std::vector<float> sigmas{2.0f};
  float blurSigma = 0;
  CLI::App app{
      "strand_pipeline_overhead_bench: frames/s and latency of the C++ Pipeline on raw float32 frames"};
  app.add_option("--frames", framesPath, "raw float32 file of WxH grey frames, cycled")->required();
  app.add_option("--width", width)->capture_default_str();
  app.add_option("--height", height)->capture_default_str();
  app.add_option("--count", count, "timed frames")->capture_default_str();
  app.add_option("--warmup", warmup, "frames run first and left out")->capture_default_str();
  app.add_option("--frames-in-flight", depth)->capture_default_str();
  app.add_option("--backend", backend)->capture_default_str();
  app.add_option("--sigmas", sigmas, "Frangi scales")->delimiter(',');
  app.add_option("--blur", blurSigma, "directional blur sigma after Frangi (0: none)");
  CLI11_PARSE(app, argc, argv);
  try {
    std::ifstream in(framesPath, std::ios::binary);
    strand::require(in.good(), strand::ErrorCode::Io, framesPath, "cannot open");
    strand::require(warmup >= 1 && count >= 1 && depth >= 1, strand::ErrorCode::InvalidArgument, "counts",
                    "--warmup, --count and --frames-in-flight must be at least 1");
    in.seekg(0, std::ios::end);
    const auto bytes = static_cast<std::size_t>(in.tellg());
    const std::size_t frameFloats = static_cast<std::size_t>(width) * height;
    strand::require(bytes > 0 && bytes % (frameFloats * sizeof(float)) == 0, strand::ErrorCode::Io,
                    framesPath,
                    "size is not a whole number of " + std::to_string(width) + "x" + std::to_string(height) +
                        " float32 frames");
    std::vector<float> data(bytes / sizeof(float));
    in.seekg(0);
    in.read(reinterpret_cast<char*>(data.data()), static_cast<std::streamsize>(bytes));
    const std::size_t distinct = data.size() / frameFloats;

    auto device = strand::createBackend({backend, "", false});
    strand::PipelineOptions opt;
    opt.framesInFlight = depth;
    opt.warmupFrames = warmup;
    opt.readback = {"vesselness"};
    if (blurSigma > 0) opt.readback.push_back("blurred_direction");
    strand::Pipeline pipeline(*device, width, height, opt);
    strand::FrangiParams frangi;
    frangi.sigmas = sigmas;
    pipeline.add(strand::makeFrangiStage(frangi));
    if (blurSigma > 0) {
      strand::BlurParams blur;
      blur.sigma = blurSigma;
      pipeline.add(strand::makeDirectionalBlurStage(blur));
    }

    std::deque<std::pair<std::uint64_t, Clock::time_point>> pending;
    std::vector<double> latencyMs;
    Clock::time_point start{}, end{};
    std::size_t checksum = 0;  // keeps the results used
    const auto finishOldest = [&](int index) {
      auto [id, submitted] = pending.front();
      pending.pop_front();
      strand::FrameResult r = pipeline.wait(id);
      const Clock::time_point now = Clock::now();
      checksum += r.outputs.size();
      if (index >= warmup)
        latencyMs.push_back(std::chrono::duration<double, std::milli>(now - submitted).count());
      if (index == warmup - 1) start = now;  // the timed span starts at the last warm-up result
      end = now;
    };
    int collected = 0;
    for (int i = 0; i < warmup + count; ++i) {
      strand::ImageView view;
      view.data = data.data() + (static_cast<std::size_t>(i) % distinct) * frameFloats;
      view.width = width;
      view.height = height;
      const Clock::time_point t = Clock::now();
      if (static_cast<int>(pending.size()) == depth) finishOldest(collected++);
      pending.emplace_back(pipeline.submit(view), t);
    }
    while (!pending.empty()) finishOldest(collected++);
    const double seconds = std::chrono::duration<double>(end - start).count();
    nlohmann::ordered_json j = {
        {"api", "c++"},
        {"backend", backend},
        {"device", device->info().name},
        {"width", width},
        {"height", height},
        {"frames", count},
        {"warmup", warmup},
        {"frames_in_flight", depth},
        {"sigmas", sigmas},
        {"blur_sigma", blurSigma},
        {"seconds", seconds},
        // count results arrived between the last warm-up result and the last one.
        {"fps", seconds > 0 ? count / seconds : 0.0},
        {"latency_median_ms", percentile(latencyMs, 0.5)},
        {"latency_p90_ms", percentile(latencyMs, 0.9)},
        {"outputs_read", checksum},
    };
    for (const strand::LatencyStats& st : pipeline.latency())
      j["pipeline_latency"].push_back({{"path", st.path}, {"frames", st.frames}, {"median_ms", st.medianMs}});
    std::cout << j.dump(1) << "\n";
  } catch (const strand::Error& e) {
    std::fprintf(stderr, "strand_pipeline_overhead_bench: %s\n", e.what());
    return 2;
  }
  return 0;
}
