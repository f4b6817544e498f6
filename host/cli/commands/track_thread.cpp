// strand track-thread --rig rig.yml --left L --right R --out track.jsonl
// [options]: the stereo suture-thread tracker (tracking/thread_tracker.hpp,
// Jackson 2016 sections 3.5-3.6) over a left and a right stream, one JSON
// object per frame (docs/thread-tracking.md, "The tracker").
#include <cmath>
#include <cstdio>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "strand/cli/commands.hpp"
#include "strand/cli/progress.hpp"
#include "strand/error.hpp"
#include "strand/geometry/camera_model.hpp"
#include "strand/geometry/rig_io.hpp"
#include "strand/io/checked_file.hpp"
#include "strand/io/distinct_paths.hpp"
#include "strand/io/json.hpp"
#include "strand/io/picture_sink.hpp"
#include "strand/io/stereo_source.hpp"
#include "strand/tracking/thread_tracker.hpp"

namespace strand::cli {
namespace {

struct TrackThreadArgs {
  std::optional<std::string> rig, left, right, out, seed, overlay;
  DeviceRequest device;
  int channel = -1;
  FrangiOptions frangi;
  BlurOptions blur;
  int maxIterations = tracking::ThreadIterationOptions{}.maxIterations;
  bool noVelocity = false, fullFrame = false, json = false, quiet = false;
};

io::Json pointList(const Eigen::Matrix3Xd& m) {
  io::Json list = io::Json::array();
  const auto r = [](double v) { return std::round(v * 1e6) / 1e6; };
  for (Eigen::Index i = 0; i < m.cols(); ++i) list.push_back({r(m(0, i)), r(m(1, i)), r(m(2, i))});
  return list;
}

io::Json window(const tracking::PixelWindow& w) {
  return io::Json::array({w.x, w.y, w.width, w.height});
}

// track.jsonl's record of a frame (docs/thread-tracking.md lists the fields).
io::Json frameRecord(const tracking::ThreadTrackFrame& f) {
  io::Json j;
  j["frame"] = f.frame;
  j["ok"] = f.ok;
  if (!f.ok) j["reason"] = f.reason;
  j["initialised"] = f.initialised;
  if (f.curve) {
    const tracking::ThreadCurve& c = *f.curve;
    j["length_mm"] = c.length();
    j["points_mm"] = pointList(c.pointsEvery(1.0));
    j["control_points_mm"] = pointList(c.controlPoints());
    io::Json knots = io::Json::array();
    const Eigen::VectorXd k = c.knots();
    for (Eigen::Index i = 0; i < k.size(); ++i) knots.push_back(k(i));
    j["knots"] = std::move(knots);
    j["degree"] = tracking::ThreadCurve::kDegree;
  }
  j["iterations"] = f.iterations;
  j["residual_px"] = {{"left", f.views[0].rmsPx}, {"right", f.views[1].rmsPx}};
  j["ridge_fraction"] = {{"left", f.views[0].ridgeFraction}, {"right", f.views[1].ridgeFraction}};
  j["energy"] = {{"left", f.views[0].energy}, {"right", f.views[1].energy}};
  j["full_frame"] = f.fullFrame;
  j["window"] = {{"left", window(f.leftWindow)}, {"right", window(f.rightWindow)}};
  io::Json ms = io::Json::object();
  for (const auto& [stage, v] : f.ms) ms[stage] = v;
  j["ms"] = std::move(ms);
  return j;
}

// The curve's projection (green when ok, red when lost) and the segmented
// window (blue) over one view.
cv::Mat overlayPicture(const cv::Mat& frame, const tracking::ThreadTrackFrame& f, const geometry::View& view,
                       const tracking::PixelWindow& w) {
  cv::Mat bgr;
  if (frame.channels() == 1) {
    cv::Mat grey8 = frame;
    if (frame.depth() != CV_8U) frame.convertTo(grey8, CV_8U, frame.depth() == CV_16U ? 1.0 / 257 : 255.0);
    cv::cvtColor(grey8, bgr, cv::COLOR_GRAY2BGR);
  } else {
    cv::Mat colour = frame;
    if (frame.depth() != CV_8U) frame.convertTo(colour, CV_8U, frame.depth() == CV_16U ? 1.0 / 257 : 255.0);
    if (colour.channels() == 4) {
      cv::cvtColor(colour, bgr, cv::COLOR_BGRA2BGR);
    } else {
      bgr = colour.clone();
    }
  }
  if (!f.fullFrame) cv::rectangle(bgr, cv::Rect(w.x, w.y, w.width, w.height), {255, 128, 0}, 1);
  if (f.curve) {
    std::vector<cv::Point> line;
    const Eigen::Matrix3Xd p = f.curve->pointsEvery(1.0);
    for (Eigen::Index i = 0; i < p.cols(); ++i) {
      Eigen::Vector2d uv;
      if (geometry::tryProjectPixel(view, p.col(i), &uv) && uv.allFinite())
        line.emplace_back(cvRound(uv.x()), cvRound(uv.y()));
    }
    const cv::Scalar colour = f.ok ? cv::Scalar(0, 220, 0) : cv::Scalar(0, 0, 255);
    cv::polylines(bgr, line, false, colour, 1, cv::LINE_AA);
  }
  return bgr;
}

Eigen::Vector2i parseSeed(const std::string& text) {
  const auto comma = text.find(',');
  require(comma != std::string::npos, ErrorCode::InvalidArgument, "--seed",
          "expected x,y (pixels of the left image), got '" + text + "'");
  const int x = parseInt(text.substr(0, comma), "--seed x");
  const int y = parseInt(text.substr(comma + 1), "--seed y");
  return {x, y};
}

int runTrackThread(const TrackThreadArgs& args) {
  require(args.rig.has_value(), ErrorCode::InvalidArgument, "--rig", "the rig file (rig.yml) is required");
  require(args.left.has_value(), ErrorCode::InvalidArgument, "--left",
          "the left stream is required: a glob of images or a video");
  require(args.right.has_value(), ErrorCode::InvalidArgument, "--right",
          "the right stream is required: a glob of images or a video");
  require(args.out.has_value(), ErrorCode::InvalidArgument, "--out", "the output track (JSONL) is required");
  io::requireDistinctOutputs({{"--rig", *args.rig}, {"--left", *args.left}, {"--right", *args.right}},
                             {{"--out", *args.out}});
  require(args.maxIterations >= 1 && args.maxIterations <= 10000, ErrorCode::InvalidArgument,
          "--max-iterations", "must be 1..10000, got " + std::to_string(args.maxIterations));
  require(args.channel >= -1 && args.channel <= 2, ErrorCode::InvalidArgument, "--channel",
          "must be -1, 0, 1 or 2, got " + std::to_string(args.channel));

  tracking::ThreadTrackerOptions options;
  {
    // The tracker's Frangi defaults (dark, sigmas 1 and 1.5, c = auto)
    // unless the options say otherwise.
    FrangiParams p = args.frangi.params();
    if (!args.frangi.sigma && !args.frangi.sigmas) p.sigmas = options.frangi.sigmas;
    if (!args.frangi.bright) p.polarity = Polarity::Dark;
    p.validate();
    options.frangi = p;
  }
  options.blur = args.blur.params();
  options.iteration.maxIterations = args.maxIterations;
  options.velocity = !args.noVelocity;
  options.fullFrame = args.fullFrame;
  if (args.seed) options.seed = parseSeed(*args.seed);
  options.validate();

  const geometry::StereoRig rig = geometry::readRig(*args.rig);
  if (options.seed) {
    const Eigen::Vector2i s = *options.seed;
    require(s.x() >= 0 && s.y() >= 0 && s.x() < rig.left.width && s.y() < rig.left.height,
            ErrorCode::InvalidArgument, "--seed",
            "(" + std::to_string(s.x()) + ", " + std::to_string(s.y()) + ") is outside the " +
                std::to_string(rig.left.width) + "x" + std::to_string(rig.left.height) + " left image");
  }
  io::SourceOptions so;
  auto leftSource = io::openSource(*args.left, so);
  auto rightSource = io::openSource(*args.right, so);
  const auto leftFrames = leftSource->info().frames, rightFrames = rightSource->info().frames;
  // Known lengths are checked before any work; a video that ends early
  // shows as an error of the pair source.
  if (leftSource->info().kind == io::InputKind::Sequence &&
      rightSource->info().kind == io::InputKind::Sequence)
    require(*leftFrames == *rightFrames, ErrorCode::InvalidArgument, "--left/--right",
            "the streams differ in length: " + std::to_string(*leftFrames) + " left frames, " +
                std::to_string(*rightFrames) + " right frames");
  auto stereo = io::pairStreams(std::move(leftSource), std::move(rightSource));

  std::unique_ptr<io::PictureSink> overlayLeft, overlayRight;
  if (args.overlay) {
    overlayLeft = io::openPictureSink(*args.overlay + "/left", io::kDefaultFps, "left", "--overlay");
    overlayRight = io::openPictureSink(*args.overlay + "/right", io::kDefaultFps, "right", "--overlay");
  }
  const std::unique_ptr<Backend> backend = openBackend(args.device);
  tracking::ThreadTracker tracker(*backend, rig, options);
  const geometry::View views[2] = {geometry::leftView(rig), geometry::rightView(rig)};
  const io::GreyOptions grey{args.channel};

  Progress progress(stderr, Progress::modeForStderr(args.quiet), "track-thread", leftFrames,
                    Progress::steadyClock(), 1.0, "pair");
  const auto clock = Progress::steadyClock();
  const double start = clock();
  std::ostringstream out;  // written at once, atomically, when complete
  std::map<std::string, double> stageMs;
  int done = 0, lost = 0, reinitialised = 0;
  while (auto pair = stereo->next()) {
    const Image left = pair->leftGrey(grey), right = pair->rightGrey(grey);
    require(left.width() == rig.left.width && left.height() == rig.left.height, ErrorCode::InvalidImage,
            *args.rig,
            "the rig's images are " + std::to_string(rig.left.width) + "x" + std::to_string(rig.left.height) +
                ", but frame " + std::to_string(pair->index) + " is " + std::to_string(left.width()) + "x" +
                std::to_string(left.height()));
    const tracking::ThreadTrackFrame f = tracker.process(pair->index, left, right);
    out << io::dumpJson(frameRecord(f)) << "\n";
    if (overlayLeft) {
      overlayLeft->write(overlayPicture(pair->left, f, views[0], f.leftWindow), pair->index);
      overlayRight->write(overlayPicture(pair->right, f, views[1], f.rightWindow), pair->index);
    }
    for (const auto& [stage, ms] : f.ms) stageMs[stage] += ms;
    lost += f.ok ? 0 : 1;
    reinitialised += f.initialised && done > 0 ? 1 : 0;
    progress.update(++done);
  }
  progress.finish(done);
  require(done > 0, ErrorCode::InvalidArgument, "--left/--right", "the streams hold no frame");
  if (overlayLeft) {
    overlayLeft->close();
    overlayRight->close();
  }
  io::writeFileChecked(*args.out, out.str());
  const double seconds = clock() - start;
  const double fps = seconds > 0 ? done / seconds : 0.0;
  if (args.json) {
    io::Json j;
    j["frames"] = done;
    j["lost"] = lost;
    j["reinitialised"] = reinitialised;
    j["fps"] = fps;
    j["backend"] = toString(backend->kind());
    j["device"] = backend->info().name;
    io::Json ms = io::Json::object();
    for (const auto& [stage, v] : stageMs) ms[stage] = v / done;
    j["ms_per_frame"] = std::move(ms);
    j["track"] = *args.out;
    std::printf("%s\n", io::dumpJson(j).c_str());
    return 0;
  }
  std::printf("track-thread: %d frames, %d lost, %d re-initialised, %.2f frames/s -> %s\n", done, lost,
              reinitialised, fps, args.out->c_str());
  std::printf("  ms per frame:");
  for (const auto& [stage, v] : stageMs) std::printf(" %s %.1f", stage.c_str(), v / done);
  std::printf("\n");
  return 0;
}

}  // namespace

Command addTrackThread(CLI::App& strand) {
  CLI::App* app = strand.add_subcommand(
      "track-thread", "the stereo suture-thread tracker (Jackson 2016, 3.5-3.6): a 3-D curve per frame");
  auto args = std::make_shared<TrackThreadArgs>();
  addText(*app, "--rig", args->rig,
          "the calibrated rig (rig.yml, as synth-thread or calibrate-stereo write it)")
      ->type_name("rig.yml");
  addText(*app, "--left", args->left, "the left stream: a glob of images (sorted), a folder or a video")
      ->type_name("L");
  addText(*app, "--right", args->right, "the right stream, as --left")->type_name("R");
  addText(*app, "--out", args->out, "the track: one JSON object per frame")->type_name("track.jsonl");
  addText(*app, "--seed", args->seed,
          "a pixel of the left image on the thread (first frame); automatic when not given")
      ->type_name("x,y");
  addBackendOptions(*app, args->device);
  addChannelOption(*app, args->channel);
  args->frangi.cAutoByDefault = true;  // the tracker's default (docs/thread-tracking.md)
  addFrangiOptions(*app, args->frangi);
  addBlurOptions(*app, args->blur);
  addInt(*app, "--max-iterations", args->maxIterations, "curve iterations per frame at most")->type_name("N");
  app->add_flag("--no-velocity", args->noVelocity,
                "start each frame from the previous frame's curve (no constant-velocity prediction)");
  app->add_flag("--full-frame", args->fullFrame,
                "segment the whole frame every frame (not only the window around the predicted curve)");
  addText(*app, "--overlay", args->overlay, "the curve drawn over each frame: DIR/left and DIR/right PNGs")
      ->type_name("DIR");
  app->add_flag("--json", args->json, "print the summary as one JSON object");
  app->add_flag("--quiet", args->quiet, "no progress on stderr");
  return {app, [args] { return runTrackThread(*args); }};
}

}  // namespace strand::cli
