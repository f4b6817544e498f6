// strand_needle_flow_bench: time per frame of the tissue-motion needle
// detector (tracking/needle/needle_flow_detector.hpp) on each backend, on a
// generated insertion (eval::NeedleScene, 480x480 by default, 30 fps):
// flow, affine removal, min-cut and axis per pair, and the whole detect()
// call. Prints one JSON object. With --track and --truth it also writes the
// first backend's detections in track-needle's format (the flow detection
// as the fused estimate, and the nominal kinematics) and the scene's truth,
// for `strand eval-needle`.
//
//   strand_needle_flow_bench [--size 480x480] [--fps 30] [--pairs 10] [--warmup 2]
//                            [--backends cpu,vulkan,opencl] [--track T.jsonl --truth T.jsonl]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <numbers>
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

Json estimateJson(bool ok, const Eigen::Vector2d& tip, const Eigen::Vector2d& entry, double angle) {
  if (!ok)
    return {{"tip", nullptr}, {"entry", nullptr}, {"angle_deg", nullptr}, {"confidence", 0.0}, {"ok", false}};
  return {{"tip", {tip.x(), tip.y()}},
          {"entry", {entry.x(), entry.y()}},
          {"angle_deg", angle * 180.0 / std::numbers::pi},
          {"confidence", 1.0},
          {"ok", true}};
}

// One frame in track-needle's format: the flow detection stands in for the
// fused estimate.
Json trackRecord(int frame, double t, const nd::NeedleDetection& d, const nd::NeedleLine& k) {
  Json j;
  j["frame"] = frame;
  j["t"] = t;
  j["tip"] = d.ok ? Json{d.tip.x(), d.tip.y()} : Json();
  j["entry"] = d.ok ? Json{d.entry.x(), d.entry.y()} : Json();
  j["angle_deg"] = d.ok ? Json(d.angle * 180.0 / std::numbers::pi) : Json();
  j["length_px"] = d.ok ? Json((d.tip - d.entry).norm()) : Json();
  j["ok"] = d.ok;
  Json flow = estimateJson(d.ok, d.tip, d.entry, d.angle);
  flow["confidence"] = d.ok ? nd::detectionConfidence(d.line(), k) : 0.0;
  j["detectors"] = {{"flow", flow}, {"kinematics", estimateJson(true, k.tip(), k.entry, k.angle)}};
  return j;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    namespace cli = strand::cli;
    CLI::App app("Time per frame of the tissue-motion (flow) needle detector on each backend; prints JSON",
                 "strand_needle_flow_bench");
    app.formatter(cli::helpFormatter());
    app.option_defaults()->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
    std::string size = "480x480", backendsText = "cpu,vulkan,opencl", trackPath, truthPath;
    double fps = 30.0;
    int pairs = 10, warmup = 2;
    cli::addText(app, "--size", size, "frame size")->type_name("WxH");
    cli::addInt(app, "--pairs", pairs, "timed frame pairs per backend")->type_name("N");
    cli::addInt(app, "--warmup", warmup, "untimed pairs first (program builds, caches)")->type_name("N");
    cli::addFloat(app, "--fps", fps, "frame rate of the scene (the insertion moves 0.1 x size px/s)")
        ->type_name("F");
    cli::addText(app, "--track", trackPath, "write the first backend's detections here (JSON Lines)")
        ->type_name("T.jsonl");
    cli::addText(app, "--truth", truthPath, "write the scene's truth here (JSON Lines)")
        ->type_name("T.jsonl");
    cli::addText(app, "--backends", backendsText, "the backends to try (absent ones are skipped)")
        ->type_name("cpu,vulkan,opencl");
    if (const auto code = cli::parseProgram(app, argc, argv)) return *code;
    strand::require(pairs >= 1 && warmup >= 0, strand::ErrorCode::InvalidArgument, "--pairs",
                    "need --pairs >= 1 and --warmup >= 0");

    strand::eval::NeedleSceneOptions options;
    std::tie(options.width, options.height) = cli::parseSize(size);
    options.fps = fps;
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
      std::ofstream track;
      if (!trackPath.empty() && rows.empty()) {
        track.open(trackPath);
        strand::require(track.good(), strand::ErrorCode::Io, trackPath, "cannot write");
      }
      std::vector<double> total, flow, affine, segmentation, axis;
      int detected = 0;
      for (int f = 1; f < frames; ++f) {
        const nd::NeedleLine k =
            nd::kinematicLine(scene.nominalParams(), scene.feedbackAt(f / options.fps), scene.entryRow());
        const auto t0 = std::chrono::steady_clock::now();
        const nd::NeedleDetection d = detector.detect(images[f - 1], images[f], k);
        const double ms =
            std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
        if (track.is_open()) track << strand::io::dumpJson(trackRecord(f, f / options.fps, d, k)) << "\n";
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
    if (!truthPath.empty()) {
      std::ofstream truth(truthPath);
      for (int f = 1; f < frames; ++f) truth << strand::io::dumpJson(scene.truth(f).toJson()) << "\n";
      strand::require(truth.good(), strand::ErrorCode::Io, truthPath, "cannot write");
    }
    out["load_after"] = strand::eval::loadAverage();
    std::printf("%s\n", strand::io::dumpJson(out, 2).c_str());
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "strand_needle_flow_bench: %s\n", e.what());
    return 2;
  }
}
