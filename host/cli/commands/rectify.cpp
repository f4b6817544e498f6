// strand rectify --rig rig.yml (INPUT | --left L --right R) OUT: stereo
// pairs undistorted and rectified so that a scene point lies on the same
// row in both views, on the engine's remap stage (cpu, vulkan or opencl).
//
// The pairs come from one stream carrying both views (INPUT with
// --stereo-layout sbs|tb) or from two streams paired by frame index (--left
// and --right): each any INPUT form of the input layer (an image, a folder,
// a glob, a video, camera:N). OUT is a folder of PNGs
// (frame_NNNNNN_left.png, frame_NNNNNN_right.png) or a video (.avi, .mp4,
// .mkv) of the two rectified views side by side.
#include <cstdio>
#include <opencv2/imgproc.hpp>

#include "strand/cli/commands.hpp"
#include "strand/cli/progress.hpp"
#include "strand/error.hpp"
#include "strand/frames_in_flight.hpp"
#include "strand/geometry/calibration_plausibility.hpp"
#include "strand/geometry/rectify_maps.hpp"
#include "strand/geometry/rig_io.hpp"
#include "strand/io/distinct_paths.hpp"
#include "strand/io/json.hpp"
#include "strand/io/picture_sink.hpp"
#include "strand/io/stereo_source.hpp"
#include "strand/pipeline.hpp"
#include "strand/remap.hpp"

namespace strand::cli {
namespace {

struct RectifyArgs {
  std::vector<std::string> positionals;  // [INPUT] OUT
  std::string rig;
  std::optional<std::string> left, right, layout;
  std::optional<int> start, frames, step, lines;
  std::optional<float> fps;
  DeviceRequest device;
  bool json = false, quiet = false;
};

// A view as the engine's float image: grey stays one channel, colour is
// BGR (alpha dropped); 8- and 16-bit scale to [0, 1], float is taken as is.
Image toEngine(const cv::Mat& view) {
  cv::Mat m = view;
  if (m.channels() == 4) cv::cvtColor(m, m, cv::COLOR_BGRA2BGR);
  const double scale = m.depth() == CV_8U ? 1.0 / 255 : m.depth() == CV_16U ? 1.0 / 65535 : 1.0;
  cv::Mat f;
  m.convertTo(f, CV_MAKETYPE(CV_32F, m.channels()), scale);
  Image out(f.cols, f.rows, f.channels());
  for (int y = 0; y < f.rows; ++y)
    std::copy_n(f.ptr<float>(y), static_cast<std::size_t>(f.cols) * f.channels(), out.row(y));
  return out;
}

// The 8-bit BGR picture a PictureSink takes.
cv::Mat toPicture(const Image& image) {
  cv::Mat f(image.height(), image.width(), CV_MAKETYPE(CV_32F, image.channels()),
            const_cast<float*>(image.data()));
  cv::Mat out;
  f.convertTo(out, CV_8U, 255.0);
  if (out.channels() == 1) cv::cvtColor(out, out, cv::COLOR_GRAY2BGR);
  return out;
}

// n horizontal lines, evenly spaced: after rectification a scene point
// lies on the same line in both views.
void drawLines(cv::Mat& picture, int n) {
  for (int k = 0; k < n; ++k) {
    const int y = static_cast<int>((k + 0.5) * picture.rows / n);
    cv::line(picture, {0, y}, {picture.cols - 1, y}, cv::Scalar(0, 255, 0), 1);
  }
}

struct Pending {
  int index = 0;
  double timestampMs = 0;
  bool left = true;
};

int runRectify(const RectifyArgs& args) {
  const bool twoStreams = args.left || args.right;
  require(!twoStreams || (args.left && args.right), ErrorCode::InvalidArgument, "rectify",
          "--left and --right go together (or give one INPUT with --stereo-layout)");
  require(!(twoStreams && args.layout), ErrorCode::InvalidArgument, "--stereo-layout",
          "is for one INPUT carrying both views, not for --left/--right");
  const std::size_t wanted = twoStreams ? 1 : 2;
  require(args.positionals.size() == wanted, ErrorCode::InvalidArgument, "rectify",
          twoStreams
              ? "expected OUT after --left L --right R (strand rectify --rig rig.yml --left L --right R OUT)"
              : "expected INPUT and OUT (strand rectify --rig rig.yml INPUT OUT [--stereo-layout sbs|tb])");
  const std::string out = args.positionals.back();
  // OUT is a folder of distinctly named PNGs or one video.
  io::requireDistinctOutputs({{"INPUT", twoStreams ? std::nullopt : std::optional(args.positionals[0])},
                              {"--left", args.left},
                              {"--right", args.right},
                              {"--rig", args.rig}},
                             {{"OUT", out}}, true);
  const std::string inputName = twoStreams ? *args.left + " + " + *args.right : args.positionals[0];
  const io::StereoLayout layout = io::parseStereoLayout(args.layout.value_or("sbs"));
  require(!args.lines || *args.lines >= 1, ErrorCode::InvalidArgument, "--lines", "must be >= 1");

  const geometry::StereoRig rig = geometry::readRig(args.rig);
  for (const std::string& w : geometry::implausibleRig(rig))
    std::fprintf(stderr, "strand: warning: implausible calibration in %s: %s\n", args.rig.c_str(), w.c_str());
  const geometry::RectificationMaps maps = geometry::rectificationMaps(rig);
  const int width = rig.left.width, height = rig.left.height;

  io::SourceOptions source;
  if (args.start) source.range.start = *args.start;
  if (args.frames) source.range.count = *args.frames;
  if (args.step) source.range.step = *args.step;
  if (args.fps) source.fps = *args.fps;
  io::validateOptions(source);
  const double fps = args.fps ? *args.fps : io::kDefaultFps;
  // The output before the work, so that a bad path costs nothing.
  const bool video = io::isVideoPath(out);
  std::unique_ptr<io::PictureSink> sinkLeft, sinkRight;
  sinkLeft = io::openPictureSink(out, fps, video ? "rectified" : "left", "OUT");
  if (!video) sinkRight = io::openPictureSink(out, fps, "right", "OUT");

  std::unique_ptr<io::FrameSource> first =
      io::openSource(twoStreams ? *args.left : args.positionals[0], source);
  const std::optional<int> total = first->info().frames;
  std::unique_ptr<io::StereoSource> stereo =
      twoStreams ? io::pairStreams(std::move(first), io::openSource(*args.right, source))
                 : io::splitStream(std::move(first), layout);
  auto backend = openBackend(args.device);

  PipelineOptions options;
  options.framesInFlight = 4;  // two pairs: left and right are frames of one pipeline
  options.warmupFrames = 0;
  options.readback = {"remapped"};
  std::unique_ptr<Pipeline> pipeline;  // its channel count comes from the first pair
  Progress progress(stderr, Progress::modeForStderr(args.quiet), "rectify", total, Progress::steadyClock(),
                    1.0, "pair");
  int pairs = 0;
  cv::Mat leftPicture;
  double leftMs = 0;
  FramesInFlight<Pending> inFlight(options.framesInFlight - 1, [&](Pending& p, FrameResult& r) {
    cv::Mat picture = toPicture(r.outputs.at("remapped"));
    if (args.lines) drawLines(picture, *args.lines);
    double ms = 0;
    for (const Timing& t : r.stageTimes) ms += t.ms;
    if (p.left) {
      leftPicture = picture;
      leftMs = ms;
      return;
    }
    if (video) {
      cv::Mat both;
      cv::hconcat(leftPicture, picture, both);
      sinkLeft->write(both, p.index);
    } else {
      sinkLeft->write(leftPicture, p.index);
      sinkRight->write(picture, p.index);
    }
    ++pairs;
    if (args.json) {
      io::Json j;
      j["record"] = "pair";
      j["frame"] = p.index;
      j["timestamp_ms"] = p.timestampMs;
      j["ms"] = {{"left", leftMs}, {"right", ms}};
      std::printf("%s\n", io::dumpJson(j).c_str());
    }
    progress.update(pairs);
  });
  const auto clock = Progress::steadyClock();
  const double t0 = clock();
  int channels = 0;
  while (auto pair = stereo->next()) {
    for (const cv::Mat* view : {&pair->left, &pair->right}) {
      require(view->cols == width && view->rows == height, ErrorCode::InvalidArgument,
              inputName + " frame " + std::to_string(pair->index),
              std::string(view == &pair->left ? "left" : "right") + " view is " + std::to_string(view->cols) +
                  "x" + std::to_string(view->rows) + " but the rig " + args.rig + " was calibrated at " +
                  std::to_string(width) + "x" + std::to_string(height));
    }
    const Image l = toEngine(pair->left), r = toEngine(pair->right);
    if (!pipeline) {
      channels = l.channels();
      options.inputs = {{"image", channels}, {"map", 2}};
      pipeline = std::make_unique<Pipeline>(*backend, width, height, options);
      RemapParams remap;
      remap.channels = channels;
      pipeline->add(makeRemapStage(remap));
    }
    inFlight.submit(*pipeline, {{"image", l}, {"map", maps.left}}, {pair->index, pair->timestampMs, true});
    inFlight.submit(*pipeline, {{"image", r}, {"map", maps.right}}, {pair->index, pair->timestampMs, false});
  }
  if (pipeline) inFlight.drain(*pipeline);
  require(pairs > 0, ErrorCode::Io, inputName, "no frames in " + source.range.describe());
  progress.finish(pairs);
  sinkLeft->close();
  if (sinkRight) sinkRight->close();
  const double seconds = clock() - t0;
  if (args.json) {
    io::Json j;
    j["record"] = "summary";
    j["input"] = inputName;
    j["layout"] = twoStreams ? "two streams" : io::toString(layout);
    j["rig"] = args.rig;
    j["out"] = out;
    j["pairs"] = pairs;
    j["width"] = width;
    j["height"] = height;
    j["channels"] = channels;
    j["backend"] = toString(backend->kind());
    j["device"] = backend->info().name;
    j["fps"] = seconds > 0 ? pairs / seconds : 0.0;
    std::printf("%s\n", io::dumpJson(j).c_str());
  } else {
    std::printf("%s: %d pairs, %dx%d on %s (%s), %.1f pairs/s -> %s\n", inputName.c_str(), pairs, width,
                height, toString(backend->kind()), backend->info().name.c_str(),
                seconds > 0 ? pairs / seconds : 0.0, out.c_str());
  }
  return 0;
}

}  // namespace

Command addRectify(CLI::App& strand) {
  CLI::App* app =
      strand.add_subcommand("rectify", "undistort and rectify stereo pairs with a calibrated rig");
  auto args = std::make_shared<RectifyArgs>();
  app->add_option(
         "INPUT OUT", args->positionals,
         "INPUT: one stream carrying both views (an image, folder, glob, video or camera:N; split by "
         "--stereo-layout), omitted with --left/--right; OUT: a folder of PNGs or a video (.avi, "
         ".mp4, .mkv) of both views side by side")
      ->type_name("");
  addText(*app, "--rig", args->rig, "the calibrated rig (calibrate-stereo's FileStorage YAML)")
      ->type_name("rig.yml")
      ->required();
  addText(*app, "--left", args->left, "the left stream (any INPUT form), with --right instead of INPUT")
      ->type_name("L");
  addText(*app, "--right", args->right, "the right stream, paired with --left by frame index")
      ->type_name("R");
  addText(*app, "--stereo-layout", args->layout, "how INPUT carries the views: sbs (side by side) or tb")
      ->type_name("sbs|tb")
      ->default_str("sbs");
  addBackendOptions(*app, args->device);
  addMaxPixelsOption(*app);
  addInt(*app, "--lines", args->lines, "draw N horizontal check lines on both views (default: none)")
      ->type_name("N");
  addInt(*app, "--start", args->start, "first frame (source index)")->type_name("N");
  addInt(*app, "--frames", args->frames, "number of pairs (default: to the end)")->type_name("N");
  addInt(*app, "--step", args->step, "take every Nth frame")->type_name("N");
  addFloat(*app, "--fps", args->fps, "the output video's frame rate, and the timestamps' fallback")
      ->type_name("F");
  app->add_flag("--json", args->json, "JSON Lines on stdout: one record per pair, then a summary");
  app->add_flag("--quiet", args->quiet, "no progress on stderr");
  return {app, [args] { return runRectify(*args); }};
}

}  // namespace strand::cli
