// strand synth-needle --out DIR: an ultrasound needle insertion
// (eval/synthetic_ultrasound.hpp) with its 100 Hz kinematics stream, the
// nominal (deliberately wrong) and true calibrations and the per-frame
// truth, so that the needle tracker can be tried without a scanner.
#include <cstdio>
#include <filesystem>
#include <opencv2/imgproc.hpp>
#include <sstream>
#include <tuple>

#include "strand/cli/commands.hpp"
#include "strand/cli/progress.hpp"
#include "strand/error.hpp"
#include "strand/eval/synthetic_ultrasound.hpp"
#include "strand/io/checked_file.hpp"
#include "strand/io/json.hpp"
#include "strand/io/picture_sink.hpp"
#include "strand/tracking/needle/kinematics_io.hpp"

namespace strand::cli {
namespace {

struct SynthNeedleArgs {
  std::optional<std::string> out;
  int frames = 150;
  std::string size = "480x480";
  double fps = 30.0;
  int seed = 1;
  bool video = false, json = false, quiet = false;
};

}  // namespace

static int runSynthNeedle(const SynthNeedleArgs& args) {
  require(args.out.has_value(), ErrorCode::InvalidArgument, "--out", "the output directory is required");
  require(args.frames >= 1 && args.frames <= 100000, ErrorCode::InvalidArgument, "--frames",
          "must be 1..100000, got " + std::to_string(args.frames));
  require(args.seed >= 0, ErrorCode::InvalidArgument, "--seed", "must be non-negative");
  eval::NeedleSceneOptions options;
  std::tie(options.width, options.height) = parseSize(args.size);
  options.fps = args.fps;
  options.seed = static_cast<std::uint32_t>(args.seed);
  options.validate();

  const std::filesystem::path out = *args.out;
  std::error_code ec;
  std::filesystem::create_directories(out, ec);
  require(!ec, ErrorCode::Io, "--out", "cannot create " + out.string() + ": " + ec.message());
  const std::string framesPath = (out / (args.video ? "frames.avi" : "frames")).string();
  const auto sink = io::openPictureSink(framesPath, options.fps, "needle", "--out");
  const std::string truthPath = (out / "truth.jsonl").string();
  std::ostringstream truth;  // written at once, atomically, when complete

  const eval::NeedleScene scene(options);
  const std::string nominalPath = (out / "calibration_nominal.yml").string();
  const std::string truePath = (out / "calibration_true.yml").string();
  const std::string kinematicsPath = (out / "kinematics.csv").string();
  tracking::needle::writeKinematicParams(nominalPath, scene.nominalParams());
  tracking::needle::writeKinematicParams(truePath, scene.trueParams());
  // The stream covers the frames plus 0.1 s, so the last frame has kinematics after it.
  const double duration = (args.frames - 1) / options.fps + 0.1;
  const auto samples = scene.feedbackStream(duration);
  tracking::needle::writeFeedbackCsv(kinematicsPath, samples);

  int pausedFrames = 0, tipVisibleFrames = 0;
  double minLength = 1e300, maxLength = -1e300;
  Progress progress(stderr, Progress::modeForStderr(args.quiet), "synth-needle", args.frames,
                    Progress::steadyClock());
  for (int frame = 0; frame < args.frames; ++frame) {
    const cv::Mat picture = scene.render(frame);
    if (args.video) {
      cv::Mat bgr;
      cv::cvtColor(picture, bgr, cv::COLOR_GRAY2BGR);
      sink->write(bgr, frame);
    } else {
      sink->write(picture, frame);
    }
    const eval::NeedleFrameTruth t = scene.truth(frame);
    truth << io::dumpJson(t.toJson()) << "\n";
    pausedFrames += t.paused ? 1 : 0;
    tipVisibleFrames += t.tipVisible ? 1 : 0;
    minLength = std::min(minLength, t.lengthPx);
    maxLength = std::max(maxLength, t.lengthPx);
    progress.update(frame + 1);
  }
  progress.finish(args.frames);
  sink->close();
  io::writeFileChecked(truthPath, truth.str());

  const eval::NeedleSceneOptions& o = scene.options();
  if (args.json) {
    io::Json j;
    j["frames"] = args.frames;
    j["width"] = options.width;
    j["height"] = options.height;
    j["fps"] = options.fps;
    j["seed"] = args.seed;
    j["kinematics"] = {
        {"rows", samples.size()}, {"rate_hz", o.kinematicsRate}, {"delay_s", o.kinematicsDelay}};
    j["entry_row"] = scene.entryRow();
    j["length_px"] = {{"min", minLength}, {"max", maxLength}};
    j["paused_frames"] = pausedFrames;
    j["tip_visible_frames"] = tipVisibleFrames;
    j["nominal_error"] = {{"x_off_px", scene.nominalParams().x_off - scene.trueParams().x_off},
                          {"y_off_px", scene.nominalParams().y_off - scene.trueParams().y_off},
                          {"theta_off_deg", scene.nominalParams().theta_off - scene.trueParams().theta_off}};
    j["files"] = {{"frames", framesPath},
                  {"kinematics", kinematicsPath},
                  {"calibration_nominal", nominalPath},
                  {"calibration_true", truePath},
                  {"truth", truthPath}};
    std::printf("%s\n", io::dumpJson(j).c_str());
    return 0;
  }
  std::printf("needle: %d frame%s of %dx%d at %g fps (seed %d), inserted length %.1f..%.1f px, %d paused\n",
              args.frames, args.frames == 1 ? "" : "s", options.width, options.height, options.fps, args.seed,
              minLength, maxLength, pausedFrames);
  std::printf(
      "kinematics: %zu rows at %g Hz, %.0f ms late; nominal calibration off by x_off %+.2f px, y_off %+.2f "
      "px, "
      "theta_off %+.2f deg\n",
      samples.size(), o.kinematicsRate, o.kinematicsDelay * 1000,
      scene.nominalParams().x_off - scene.trueParams().x_off,
      scene.nominalParams().y_off - scene.trueParams().y_off,
      scene.nominalParams().theta_off - scene.trueParams().theta_off);
  std::printf("-> %s/ (%s, kinematics.csv, calibration_nominal.yml, calibration_true.yml, truth.jsonl)\n",
              out.string().c_str(), args.video ? "frames.avi" : "frames/");
  return 0;
}

Command addSynthNeedle(CLI::App& strand) {
  CLI::App* app = strand.add_subcommand(
      "synth-needle", "a synthetic ultrasound needle insertion with kinematics, calibrations and truth");
  auto args = std::make_shared<SynthNeedleArgs>();
  addText(*app, "--out", args->out,
          "the output directory: frames/ (or frames.avi), kinematics.csv, calibration_nominal.yml, "
          "calibration_true.yml, truth.jsonl")
      ->type_name("DIR");
  addInt(*app, "--frames", args->frames, "number of frames")->type_name("N");
  addText(*app, "--size", args->size, "image size")->type_name("WxH");
  addFloat(*app, "--fps", args->fps, "frame rate (the insertion's time base)")->type_name("F");
  addInt(*app, "--seed", args->seed, "tissue, speckle and noise seed")->type_name("N");
  app->add_flag("--video", args->video, "write frames.avi (MJPG) instead of a PNG folder");
  app->add_flag("--json", args->json, "print what was written as one JSON object instead of the text lines");
  app->add_flag("--quiet", args->quiet, "no progress on stderr");
  return {app, [args] { return runSynthNeedle(*args); }};
}

}  // namespace strand::cli
