// strand eval-thread --track track.jsonl --truth truth.jsonl [--json]: the
// thread tracker's accuracy against synth-thread's truth (Jackson 2016,
// Eq. 3.21-3.23; eval/thread_track_eval.hpp).
#include <cmath>
#include <cstdio>

#include "strand/cli/commands.hpp"
#include "strand/error.hpp"
#include "strand/eval/thread_track_eval.hpp"
#include "strand/io/json.hpp"

namespace strand::cli {
namespace {

struct EvalThreadArgs {
  std::optional<std::string> track, truth;
  bool json = false;
};

int runEvalThread(const EvalThreadArgs& args) {
  require(args.track.has_value(), ErrorCode::InvalidArgument, "--track",
          "track-thread's track.jsonl is required");
  require(args.truth.has_value(), ErrorCode::InvalidArgument, "--truth",
          "synth-thread's truth.jsonl is required");
  const auto track = eval::readThreadTrack(*args.track);
  const auto truth = eval::readThreadTruth(*args.truth);
  const eval::ThreadTrackEvaluation e = eval::evaluateThreadTrack(track, truth);
  if (args.json) {
    io::Json j;
    j["frames"] = e.frames.size();
    j["lost"] = e.lostFrames.size();
    j["lost_frames"] = e.lostFrames;
    j["length_error_percent"] = {{"mean_abs", e.meanAbsLengthErrorPercent},
                                 {"max_abs", e.maxAbsLengthErrorPercent}};
    j["rms_mm"] = e.rmsMm;
    j["max_mm"] = e.maxMm;
    io::Json frames = io::Json::array();
    for (const eval::ThreadFrameError& f : e.frames) {
      io::Json r;
      r["frame"] = f.frame;
      r["ok"] = f.ok;
      if (f.thread >= 0) {
        r["thread"] = f.thread;
        r["length_error_percent"] = f.lengthErrorPercent;
        r["rms_mm"] = f.distance.rmsMm;
        r["max_mm"] = f.distance.maxMm;
      }
      frames.push_back(std::move(r));
    }
    j["per_frame"] = std::move(frames);
    std::printf("%s\n", io::dumpJson(j).c_str());
    return 0;
  }
  std::printf("%-6s %-4s %10s %9s %9s\n", "frame", "ok", "length %", "rms mm", "max mm");
  for (const eval::ThreadFrameError& f : e.frames) {
    if (f.thread < 0) {
      std::printf("%-6d %-4s %10s %9s %9s\n", f.frame, f.ok ? "yes" : "no", "-", "-", "-");
    } else {
      std::printf("%-6d %-4s %+10.2f %9.3f %9.3f\n", f.frame, f.ok ? "yes" : "no", f.lengthErrorPercent,
                  f.distance.rmsMm, f.distance.maxMm);
    }
  }
  std::printf(
      "overall: %zu frames, %zu lost; |length error| mean %.2f %%, max %.2f %%; RMS %.3f mm, max %.3f mm\n",
      e.frames.size(), e.lostFrames.size(), e.meanAbsLengthErrorPercent, e.maxAbsLengthErrorPercent, e.rmsMm,
      e.maxMm);
  if (!e.lostFrames.empty()) {
    std::printf("lost frames:");
    for (int f : e.lostFrames) std::printf(" %d", f);
    std::printf("\n");
  }
  return 0;
}

}  // namespace

Command addEvalThread(CLI::App& strand) {
  CLI::App* app = strand.add_subcommand(
      "eval-thread", "a thread track against the truth: length error, RMS and max distance (Eq. 3.21-3.23)");
  auto args = std::make_shared<EvalThreadArgs>();
  addText(*app, "--track", args->track, "track-thread's output")->type_name("track.jsonl");
  addText(*app, "--truth", args->truth, "synth-thread's truth")->type_name("truth.jsonl");
  app->add_flag("--json", args->json, "print the evaluation as one JSON object");
  return {app, [args] { return runEvalThread(*args); }};
}

}  // namespace strand::cli
