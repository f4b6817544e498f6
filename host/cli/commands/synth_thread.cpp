// strand synth-thread CASE --out DIR: a stereo sequence of suture threads of
// known 3-D shape (eval/synthetic_thread.hpp) with its rig file and ground
// truth, so that the thread tracker can be tried without cameras.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <opencv2/imgproc.hpp>
#include <sstream>
#include <tuple>

#include "strand/cli/commands.hpp"
#include "strand/cli/progress.hpp"
#include "strand/error.hpp"
#include "strand/eval/synthetic_thread.hpp"
#include "strand/geometry/rig_io.hpp"
#include "strand/io/checked_file.hpp"
#include "strand/io/json.hpp"
#include "strand/io/picture_sink.hpp"

namespace strand::cli {
namespace {

struct SynthThreadArgs {
  std::string name;
  std::optional<std::string> out;
  int frames = 30;
  std::string size = "640x480";
  double fps = 30.0;
  int seed = 1;
  bool video = false, json = false, quiet = false;
  double diameter = eval::ThreadSceneOptions{}.diameterMm;
  double blur = eval::ThreadSceneOptions{}.blurSigmaPx;
  double noise = eval::ThreadSceneOptions{}.noiseSigma;
};

}  // namespace

static int runSynthThread(const SynthThreadArgs& args) {
  std::string cases;
  for (const std::string& n : eval::threadCaseNames()) cases += (cases.empty() ? "" : ", ") + n;
  require(!args.name.empty(), ErrorCode::InvalidArgument, "CASE", "expected a case (cases: " + cases + ")");
  const eval::ThreadCase threadCase = eval::parseThreadCase(args.name);
  require(args.out.has_value(), ErrorCode::InvalidArgument, "--out", "the output directory is required");
  require(args.frames >= 1 && args.frames <= 100000, ErrorCode::InvalidArgument, "--frames",
          "must be 1..100000, got " + std::to_string(args.frames));
  require(args.seed >= 0, ErrorCode::InvalidArgument, "--seed", "must be non-negative");
  eval::ThreadSceneOptions options;
  std::tie(options.width, options.height) = parseSize(args.size);
  options.fps = args.fps;
  options.seed = static_cast<std::uint32_t>(args.seed);
  options.diameterMm = args.diameter;
  options.blurSigmaPx = args.blur;
  options.noiseSigma = args.noise;
  options.validate();

  const std::filesystem::path out = *args.out;
  std::error_code ec;
  std::filesystem::create_directories(out, ec);
  require(!ec, ErrorCode::Io, "--out", "cannot create " + out.string() + ": " + ec.message());
  const std::string leftPath = (out / (args.video ? "left.avi" : "left")).string();
  const std::string rightPath = (out / (args.video ? "right.avi" : "right")).string();
  const auto left = io::openPictureSink(leftPath, options.fps, "left", "--out");
  const auto right = io::openPictureSink(rightPath, options.fps, "right", "--out");
  std::ostringstream truth;  // written at once, atomically, when complete

  const eval::ThreadScene scene(threadCase, options);
  geometry::writeRig((out / "rig.yml").string(), scene.rig());
  double minLength = 1e300, maxLength = 0;
  std::size_t threadCount = 0;
  Progress progress(stderr, Progress::modeForStderr(args.quiet), "synth-thread", args.frames,
                    Progress::steadyClock());
  for (int frame = 0; frame < args.frames; ++frame) {
    const std::vector<tracking::ThreadCurve> threads = scene.threads(frame);
    const eval::StereoPicture pair = scene.render(frame, threads);
    if (args.video) {
      cv::Mat bgr;
      cv::cvtColor(pair.left, bgr, cv::COLOR_GRAY2BGR);
      left->write(bgr, frame);
      cv::cvtColor(pair.right, bgr, cv::COLOR_GRAY2BGR);
      right->write(bgr, frame);
    } else {
      left->write(pair.left, frame);
      right->write(pair.right, frame);
    }
    truth << io::dumpJson(scene.truth(frame, threads)) << "\n";
    threadCount = threads.size();
    for (const tracking::ThreadCurve& t : threads) {
      minLength = std::min(minLength, t.length());
      maxLength = std::max(maxLength, t.length());
    }
    progress.update(frame + 1);
  }
  progress.finish(args.frames);
  left->close();
  right->close();
  io::writeFileChecked((out / "truth.jsonl").string(), truth.str());

  const geometry::StereoRig& rig = scene.rig();
  if (args.json) {
    io::Json j;
    j["case"] = eval::toString(threadCase);
    j["frames"] = args.frames;
    j["width"] = options.width;
    j["height"] = options.height;
    j["fps"] = options.fps;
    j["seed"] = args.seed;
    j["threads"] = threadCount;
    j["diameter_mm"] = options.diameterMm;
    j["blur_px"] = options.blurSigmaPx;
    j["noise"] = options.noiseSigma;
    j["length_mm"] = {{"min", minLength}, {"max", maxLength}};
    j["rig"] = {{"f_px", rig.left.K(0, 0)},
                {"baseline_mm", rig.rightFromLeft.t.norm()},
                {"working_depth_mm", eval::kWorkingDepthMm}};
    j["files"] = {{"left", leftPath},
                  {"right", rightPath},
                  {"rig", (out / "rig.yml").string()},
                  {"truth", (out / "truth.jsonl").string()}};
    std::printf("%s\n", io::dumpJson(j).c_str());
    return 0;
  }
  std::printf(
      "%s: %d frame%s of %dx%d at %g fps (seed %d), %zu thread%s, %.1f mm diameter, length %.1f..%.1f mm\n",
      eval::toString(threadCase), args.frames, args.frames == 1 ? "" : "s", options.width, options.height,
      options.fps, args.seed, threadCount, threadCount == 1 ? "" : "s", options.diameterMm, minLength,
      maxLength);
  std::printf("rig: f %.1f px, baseline %.1f mm, working depth %.0f mm\n", rig.left.K(0, 0),
              rig.rightFromLeft.t.norm(), eval::kWorkingDepthMm);
  std::printf("-> %s/ (%s, %s, rig.yml, truth.jsonl)\n", out.string().c_str(),
              args.video ? "left.avi" : "left/", args.video ? "right.avi" : "right/");
  return 0;
}

Command addSynthThread(CLI::App& strand) {
  CLI::App* app = strand.add_subcommand("synth-thread",
                                        "a synthetic stereo sequence of suture threads with rig and truth");
  auto args = std::make_shared<SynthThreadArgs>();
  std::string cases;
  for (const std::string& n : eval::threadCaseNames()) cases += (cases.empty() ? "" : ", ") + n;
  addText(*app, "CASE", args->name, "the scene: " + cases)->type_name("");
  addText(*app, "--out", args->out, "the output directory: left/ right/ (or videos), rig.yml, truth.jsonl")
      ->type_name("DIR");
  addInt(*app, "--frames", args->frames, "number of frames")->type_name("N");
  addText(*app, "--size", args->size, "image size")->type_name("WxH");
  addFloat(*app, "--fps", args->fps, "frame rate (the motion's time base)")->type_name("F");
  addInt(*app, "--seed", args->seed, "texture and noise seed")->type_name("S");
  app->add_flag("--video", args->video, "write left.avi and right.avi (MJPG) instead of PNG folders");
  app->add_flag("--json", args->json, "print what was written as one JSON object instead of the text lines");
  app->add_flag("--quiet", args->quiet, "no progress on stderr");
  addFloat(*app, "--diameter", args->diameter, "thread diameter (mm)")->type_name("MM");
  addFloat(*app, "--blur", args->blur, "Gaussian blur sigma (px)")->type_name("PX");
  addFloat(*app, "--noise", args->noise, "noise sigma (grey levels)")->type_name("SIGMA");
  return {app, [args] { return runSynthThread(*args); }};
}

}  // namespace strand::cli
