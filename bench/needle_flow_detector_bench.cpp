// strand_needle_flow_bench: time per frame of the tissue-motion needle
// detector (tracking/needle/needle_flow_detector.hpp) on each backend, on a
// generated insertion (eval::NeedleScene, 480x480 by default, 30 fps):
// flow, affine removal, min-cut and axis per pair, and the whole detect()
// call. Prints one JSON object.
//
//   strand_needle_flow_bench [--size 480x480] [--pairs 10] [--warmup 2]
//                            [--backends cpu,vulkan,opencl]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <sstream>
#include <string>
#include <vector>

#include "strand/cli/app.hpp"
#include "strand/device.hpp"
#include "strand/error.hpp"
#include "strand/eval/machine_info.hpp"
#include "strand/eval/synthetic_ultrasound.hpp"
#include "strand/io/convert.hpp"
#include "strand/io/json.hpp"
#include "strand/tracking/needle/kinematics.hpp"
#include "strand/tracking/needle/needle_flow_detector.hpp"

namespace {

namespace nd = strand::tracking::needle;
using strand::io::Json;

std::vector<std::string> splitComma(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream in(text);
  for (std::string item; std::getline(in, item, ',');)
    if (!item.empty()) out.push_back(item);
  return out;
}

Json summary(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  double sum = 0;
  for (double x : v) sum += x;
  return {{"median", v[v.size() / 2]},
          {"mean", sum / static_cast<double>(v.size())},
          {"min", v.front()},
          {"max", v.back()}};
}

}  // namespace

int main(int argc, char** argv) {
  try {
    namespace cli = strand::cli;
    CLI::App app("Time per frame of the tissue-motion (flow) needle detector on each backend; prints JSON",
                 "strand_needle_flow_bench");
    app.formatter(cli::helpFormatter());
    app.option_defaults()->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
    std::string size = "480x480", backendsText = "cpu,vulkan,opencl";
    int pairs = 10, warmup = 2;
    cli::addText(app, "--size", size, "frame size")->type_name("WxH");
    cli::addInt(app, "--pairs", pairs, "timed frame pairs per backend")->type_name("N");
    cli::addInt(app, "--warmup", warmup, "untimed pairs first (program builds, caches)")->type_name("N");
    cli::addText(app, "--backends", backendsText, "the backends to try (absent ones are skipped)")
        ->type_name("cpu,vulkan,opencl");
    if (const auto code = cli::parseProgram(app, argc, argv)) return *code;
    strand::require(pairs >= 1 && warmup >= 0, strand::ErrorCode::InvalidArgument, "--pairs",
                    "need --pairs >= 1 and --warmup >= 0");

    strand::eval::NeedleSceneOptions options;
    std::tie(options.width, options.height) = cli::parseSize(size);
    const strand::eval::NeedleScene scene(options);
    // Frames 1..: the first insertion (1.6 s = 48 frames at 30 fps).
    const int frames = warmup + pairs + 1;
    std::vector<strand::Image> images;
    for (int f = 0; f < frames; ++f) images.push_back(strand::io::toGrey(scene.render(f)));

    Json out;
    out["bench"] = "needle_flow_detector";
    out["width"] = options.width;
    out["height"] = options.height;
    out["pairs"] = pairs;
    out["warmup"] = warmup;
    out["cpu"] = strand::eval::cpuModel();
    out["load_before"] = strand::eval::loadAverage();
    Json rows = Json::array();
    for (const std::string& name : splitComma(backendsText)) {
      std::string why;
      if (strand::enumerateDevices(strand::parseBackendKind(name), &why).empty()) {
        std::fprintf(stderr, "strand_needle_flow_bench: %s skipped: %s\n", name.c_str(), why.c_str());
        continue;
      }
      strand::DeviceRequest request;
      request.backend = name;
      const auto backend = strand::createBackend(request);
      nd::FlowNeedleDetector detector(*backend);
      std::vector<double> total, flow, affine, segmentation, axis;
      int detected = 0;
      for (int f = 1; f < frames; ++f) {
        const nd::NeedleLine k =
            nd::kinematicLine(scene.nominalParams(), scene.feedbackAt(f / options.fps), scene.entryRow());
        const auto t0 = std::chrono::steady_clock::now();
        const nd::NeedleDetection d = detector.detect(images[f - 1], images[f], k);
        const double ms =
            std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
        if (f <= warmup) continue;
        const nd::FlowDetectorTrace& t = detector.trace();
        total.push_back(ms);
        flow.push_back(t.flowMs);
        affine.push_back(t.affineMs);
        segmentation.push_back(t.segmentationMs);
        axis.push_back(t.axisMs);
        detected += d.ok ? 1 : 0;
      }
      Json row;
      row["backend"] = strand::toString(backend->kind());
      row["device"] = backend->info().name;
      row["ms_per_frame"] = summary(total);
      row["fps"] = 1000.0 / summary(total)["median"].get<double>();
      row["stages_ms_median"] = {{"flow", summary(flow)["median"]},
                                 {"affine", summary(affine)["median"]},
                                 {"segmentation", summary(segmentation)["median"]},
                                 {"axis", summary(axis)["median"]}};
      row["detected"] = detected;
      rows.push_back(std::move(row));
    }
    out["backends"] = std::move(rows);
    out["load_after"] = strand::eval::loadAverage();
    std::printf("%s\n", strand::io::dumpJson(out, 2).c_str());
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "strand_needle_flow_bench: %s\n", e.what());
    return 2;
  }
}
