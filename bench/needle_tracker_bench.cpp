// strand_needle_tracker_bench: the whole fused needle tracker
// (tracking/needle/needle_tracker.hpp) in frames per second on one backend
// (cpu by default) at 480x480, on the generator's default insertion, and
// each stage's share of the frame time. Prints one JSON object.
#include <chrono>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "strand/cli/app.hpp"
#include "strand/device.hpp"
#include "strand/error.hpp"
#include "strand/eval/machine_info.hpp"
#include "strand/eval/synthetic_ultrasound.hpp"
#include "strand/io/json.hpp"
#include "strand/tracking/needle/needle_tracker.hpp"

using strand::io::Json;
namespace nd = strand::tracking::needle;

int main(int argc, char** argv) {
  try {
    namespace cli = strand::cli;
    CLI::App app("Frames per second of the whole needle tracker and each stage's share; prints JSON",
                 "strand_needle_tracker_bench");
    app.formatter(cli::helpFormatter());
    app.option_defaults()->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
    std::string size = "480x480", backendName = "cpu";
    double fps = 30.0;
    int frames = 12, warmup = 2;
    cli::addText(app, "--size", size, "frame size")->type_name("WxH");
    cli::addInt(app, "--frames", frames, "timed frames")->type_name("N");
    cli::addInt(app, "--warmup", warmup, "untimed frames first")->type_name("N");
    cli::addFloat(app, "--fps", fps, "frame rate of the scene")->type_name("F");
    cli::addText(app, "--backend", backendName, "the flow detector's backend")
        ->type_name("cpu|vulkan|opencl");
    if (const auto code = cli::parseProgram(app, argc, argv)) return *code;
    strand::require(frames >= 1 && warmup >= 0, strand::ErrorCode::InvalidArgument, "--frames",
                    "need --frames >= 1 and --warmup >= 0");

    strand::eval::NeedleSceneOptions options;
    std::tie(options.width, options.height) = cli::parseSize(size);
    options.fps = fps;
    const strand::eval::NeedleScene scene(options);
    const int total = warmup + frames;
    std::vector<cv::Mat> images;
    for (int f = 0; f < total; ++f) images.push_back(scene.render(f));

    strand::DeviceRequest request;
    request.backend = backendName;
    const auto backend = strand::createBackend(request);
    nd::NeedleTrackerOptions o;
    o.entryRow = scene.entryRow();
    nd::NeedleTracker tracker(scene.nominalParams(), scene.feedbackStream(total / fps + 0.1), o,
                              backend.get());
    std::map<std::string, double> ms;
    double wall = 0;
    for (int f = 0; f < total; ++f) {
      const auto t0 = std::chrono::steady_clock::now();
      const nd::TrackedNeedleFrame r = tracker.process(f, f / fps, images[f]);
      const double elapsed =
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
      if (f < warmup) continue;
      wall += elapsed;
      for (const auto& [stage, v] : r.ms) ms[stage] += v;
    }
    Json out;
    out["bench"] = "needle_tracker";
    out["width"] = options.width;
    out["height"] = options.height;
    out["frames"] = frames;
    out["warmup"] = warmup;
    out["backend"] = strand::toString(backend->kind());
    out["device"] = backend->info().name;
    out["cpu"] = strand::eval::cpuModel();
    out["load_before"] = strand::eval::loadAverage();
    out["fps"] = frames / (wall / 1000.0);
    out["ms_per_frame"] = wall / frames;
    Json stages = Json::object(), share = Json::object();
    for (const auto& [stage, v] : ms) {
      stages[stage] = v / frames;
      if (stage != "total") share[stage] = v / ms["total"];
    }
    out["stage_ms"] = stages;
    out["stage_share"] = share;
    out["load_after"] = strand::eval::loadAverage();
    std::printf("%s\n", strand::io::dumpJson(out, 2).c_str());
    return 0;
  } catch (const strand::Error& e) {
    std::fprintf(stderr, "strand_needle_tracker_bench: error: %s\n", e.what());
    return 2;
  }
}
