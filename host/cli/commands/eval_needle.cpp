// strand eval-needle --track track.jsonl --truth truth.jsonl --pixel-pitch MM
// [--json]: the rows of Chen's Table 4.1 (tip error in mm, angle error,
// dropout) for the fused track and each detector in it
// (eval/needle_eval.hpp).
#include <cmath>
#include <cstdio>
#include <string>

#include "strand/cli/commands.hpp"
#include "strand/error.hpp"
#include "strand/eval/needle_eval.hpp"
#include "strand/io/json.hpp"

namespace strand::cli {
namespace {

struct EvalNeedleArgs {
  std::optional<std::string> track, truth;
  std::optional<float> pixelPitch;
  bool json = false;
};

// "m ± sd", or "-" when the estimator never found the needle.
std::string meanSd(double mean, double sd) {
  if (!std::isfinite(mean)) return "-";
  char text[64];
  std::snprintf(text, sizeof text, "%.2f ± %.2f", mean, sd);
  return text;
}

int runEvalNeedle(const EvalNeedleArgs& args) {
  require(args.track.has_value(), ErrorCode::InvalidArgument, "--track",
          "the track (track-needle's JSONL) is required");
  require(args.truth.has_value(), ErrorCode::InvalidArgument, "--truth",
          "the truth (synth-needle's truth.jsonl) is required");
  require(args.pixelPitch.has_value(), ErrorCode::InvalidArgument, "--pixel-pitch",
          "the pixel pitch in mm is required (0.1 in Chen's data)");
  // The float's own decimal (0.1, not 0.100000001). The cheap check first:
  // a bad pitch costs no reading.
  const double pitch = io::jsonFloat(*args.pixelPitch);
  require(std::isfinite(pitch) && pitch > 0, ErrorCode::InvalidArgument, "--pixel-pitch",
          "must be > 0 mm per pixel, got " + io::Json(pitch).dump());
  const auto track = eval::readNeedleTrack(*args.track);
  const auto truth = eval::readNeedleTruth(*args.truth);
  const eval::NeedleEvaluation ev = eval::evaluateNeedleTrack(track, truth, pitch);
  if (args.json) {
    io::Json j;
    j["track"] = *args.track;
    j["truth"] = *args.truth;
    const io::Json rows = eval::toJson(ev);
    for (const auto& [key, value] : rows.items()) j[key] = value;
    std::printf("%s\n", io::dumpJson(j, 2).c_str());
    return 0;
  }
  std::printf("%s against %s: %d frames, pixel pitch %g mm\n", args.track->c_str(), args.truth->c_str(),
              ev.frames, ev.pixelPitchMm);
  std::printf("%-12s %-18s %-18s %8s %7s\n", "estimator", "tip error (mm)", "angle error (deg)", "dropout",
              "frames");
  for (const eval::NeedleErrorRow& r : ev.rows) {
    // "±" is two bytes in UTF-8: pad by hand so the columns line up.
    const std::string tip = meanSd(r.tipMeanMm, r.tipSdMm), angle = meanSd(r.angleMeanDeg, r.angleSdDeg);
    const auto pad = [](const std::string& s, std::size_t width) {
      const std::size_t shown = s.size() - (s.find("±") != std::string::npos ? 1 : 0);
      return s + std::string(shown < width ? width - shown : 0, ' ');
    };
    std::printf("%-12s %s %s %7.1f%% %7d\n", r.estimator.c_str(), pad(tip, 18).c_str(),
                pad(angle, 18).c_str(), r.dropoutPercent(), r.frames);
  }
  return 0;
}

}  // namespace

Command addEvalNeedle(CLI::App& strand) {
  CLI::App* app = strand.add_subcommand(
      "eval-needle", "a needle track against the truth: tip and angle error, dropout (Chen Table 4.1)");
  auto args = std::make_shared<EvalNeedleArgs>();
  addText(
      *app, "--track", args->track,
      "the track: one JSON object per frame (frame, tip, angle_deg, ok, detectors), as track-needle writes")
      ->type_name("TRACK.jsonl");
  addText(*app, "--truth", args->truth,
          "the truth: one JSON object per frame (frame, tip, angle_deg), as "
          "synth-needle writes")
      ->type_name("TRUTH.jsonl");
  addFloat(*app, "--pixel-pitch", args->pixelPitch, "mm per pixel, to give the tip error in mm")
      ->type_name("MM");
  app->add_flag("--json", args->json, "print the rows as one JSON object");
  return {app, [args] { return runEvalNeedle(*args); }};
}

}  // namespace strand::cli
