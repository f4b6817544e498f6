// strand calibrate-needle --frames F --kinematics kin.csv --out kin.yml: the
// offline calibration of the needle kinematics (Chen §4.1.1, Eq. 4.3) from
// a recorded insertion: frames matched to the feedback at their capture
// time, the tip detected in each, the eight parameters fitted robustly
// (tracking/needle/offline_calibration.hpp).
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <opencv2/core.hpp>
#include <sstream>

#include "strand/cli/commands.hpp"
#include "strand/cli/progress.hpp"
#include "strand/error.hpp"
#include "strand/io/checked_file.hpp"
#include "strand/io/convert.hpp"
#include "strand/io/frame_source.hpp"
#include "strand/io/json.hpp"
#include "strand/tracking/needle/kinematics_io.hpp"
#include "strand/tracking/needle/offline_calibration.hpp"

namespace strand::cli {
namespace {

namespace nd = tracking::needle;

struct CalibrateNeedleArgs {
  std::optional<std::string> frames, kinematics, out, calibration, timestamps;
  std::optional<float> fps, entryRow;
  std::string detector = "hough";
  int minDetections = nd::OfflineCalibrationOptions{}.minDetections;
  bool json = false, quiet = false;
};

// Any frame the sources deliver as the detectors' 8-bit grey.
cv::Mat grey8(const io::Frame& frame) {
  cv::Mat out;
  io::toMat(frame.grey()).convertTo(out, CV_8U, 255.0);
  return out;
}

io::Json paramsJson(const nd::KinematicParams& p) {
  io::Json j = io::Json::object();
  const auto v = p.toVector();
  for (int i = 0; i < nd::KinematicParams::kCount; ++i) j[nd::KinematicParams::names()[i]] = v[i];
  return j;
}

}  // namespace

static int runCalibrateNeedle(const CalibrateNeedleArgs& args) {
  require(args.frames.has_value(), ErrorCode::InvalidArgument, "--frames", "the frames are required");
  require(args.kinematics.has_value(), ErrorCode::InvalidArgument, "--kinematics",
          "the kinematics CSV is required");
  require(args.out.has_value(), ErrorCode::InvalidArgument, "--out",
          "the output calibration YAML is required");
  require(!(args.fps && args.timestamps), ErrorCode::InvalidArgument, "--timestamps",
          "give --fps or --timestamps, not both");
  if (args.fps)
    require(std::isfinite(*args.fps) && *args.fps > 0, ErrorCode::InvalidArgument, "--fps", "must be > 0");
  if (args.entryRow)
    require(std::isfinite(*args.entryRow) && *args.entryRow >= 0, ErrorCode::InvalidArgument, "--entry-row",
            "must be a row >= 0");
  nd::OfflineCalibrationOptions options;
  options.detector = nd::parseCalibrationDetector(args.detector, "--detector");
  require(args.minDetections >= 8, ErrorCode::InvalidArgument, "--min-detections", "must be >= 8");
  options.minDetections = args.minDetections;

  // Every input is read and checked before the frames are.
  std::vector<nd::FeedbackSample> stream = nd::readFeedbackCsv(*args.kinematics);
  std::optional<nd::KinematicParams> nominal;
  if (args.calibration) nominal = nd::readKinematicParams(*args.calibration);
  std::vector<double> timestamps;
  if (args.timestamps) timestamps = nd::readFrameTimesCsv(*args.timestamps);
  io::SourceOptions sourceOptions;
  if (args.fps) sourceOptions.fps = *args.fps;
  const auto source = io::openSource(*args.frames, sourceOptions);
  if (args.timestamps && source->info().frames)
    require(static_cast<std::size_t>(*source->info().frames) == timestamps.size(), ErrorCode::InvalidArgument,
            "--timestamps",
            std::to_string(timestamps.size()) + " times for " + std::to_string(*source->info().frames) +
                " frames");

  std::optional<double> entryRow;
  if (args.entryRow) entryRow = *args.entryRow;
  nd::OfflineKinematicCalibrator calibrator(std::move(stream), nominal, entryRow, options);
  Progress progress(stderr, Progress::modeForStderr(args.quiet || args.json), "calibrate-needle",
                    source->info().frames, Progress::steadyClock());
  int read = 0;
  while (auto frame = source->next()) {
    double t = frame->timestampMs / 1000.0;
    if (args.timestamps) {
      require(static_cast<std::size_t>(read) < timestamps.size(), ErrorCode::InvalidArgument, "--timestamps",
              "fewer times (" + std::to_string(timestamps.size()) + ") than frames");
      t = timestamps[static_cast<std::size_t>(read)];
    }
    calibrator.addFrame(frame->index, t, grey8(*frame));
    progress.update(++read);
  }
  progress.finish(read);
  if (args.timestamps)
    require(static_cast<std::size_t>(read) == timestamps.size(), ErrorCode::InvalidArgument, "--timestamps",
            std::to_string(timestamps.size()) + " times for " + std::to_string(read) + " frames");

  const nd::OfflineCalibrationResult r = calibrator.finish();
  nd::writeKinematicParams(*args.out, r.fit.params);
  const int outliers = static_cast<int>(r.samples.size()) - r.fit.inliers;
  // Without a nominal calibration the tips are the insertion search's.
  const char* detector = r.fromNominal ? nd::toString(options.detector) : "search";

  if (args.json) {
    io::Json j;
    j["frames"] = r.framesRead;
    j["frames_with_kinematics"] = r.framesInTime;
    j["detected"] = r.detected;
    j["used"] = r.used;
    j["inliers"] = r.fit.inliers;
    j["outliers"] = outliers;
    j["detector"] = detector;
    j["entry_row"] = r.entryRow;
    j["start"] = r.fromNominal ? "nominal" : "detections";
    j["fitted"] = r.fitted;
    j["angle_sweep_deg"] = r.angleSweepDeg;
    j["residual_px"] = {{"rms_inlier", r.fit.rmsInlier},
                        {"median", r.fit.medianResidual},
                        {"robust_sigma", r.fit.robustSigma}};
    j["initial_residual_px"] = {{"rms", r.initialRms}, {"median", r.initialMedian}};
    j["params"] = paramsJson(r.fit.params);
    j["initial_params"] = paramsJson(r.initial);
    j["out"] = *args.out;
    std::printf("%s\n", io::dumpJson(j).c_str());
    return 0;
  }
  std::printf("frames: %d read, %d with kinematics, %d detected (%s), %d used\n", r.framesRead,
              r.framesInTime, r.detected, detector, r.used);
  std::printf(
      "residual: %.2f px RMS over %d inliers, median %.2f px, %d outlier%s (start from %s: RMS %.2f px, "
      "median %.2f px)\n",
      r.fit.rmsInlier, r.fit.inliers, r.fit.medianResidual, outliers, outliers == 1 ? "" : "s",
      r.fromNominal ? "the nominal calibration" : "the detections", r.initialRms, r.initialMedian);
  std::string fitted;
  for (const std::string& name : r.fitted) fitted += (fitted.empty() ? "" : ", ") + name;
  std::printf("fitted: %s (the feedback angles span %.1f deg)\n", fitted.c_str(), r.angleSweepDeg);
  const nd::KinematicParams& p = r.fit.params;
  std::printf(
      "p_l %.4f  l_off %.3f  p_theta %.5f  theta_off %.4f  x_scale %.4f  y_scale %.5f  x_off %.3f  "
      "y_off %.3f\n",
      p.p_l, p.l_off, p.p_theta, p.theta_off, p.x_scale, p.y_scale, p.x_off, p.y_off);
  std::printf("-> %s\n", args.out->c_str());
  return 0;
}

Command addCalibrateNeedle(CLI::App& strand) {
  CLI::App* app = strand.add_subcommand(
      "calibrate-needle",
      "fit the needle kinematics' eight parameters to tips detected in a recorded insertion");
  auto args = std::make_shared<CalibrateNeedleArgs>();
  addText(*app, "--frames", args->frames, "the frames: a glob, a folder of images or a video")
      ->type_name("F");
  addText(*app, "--kinematics", args->kinematics,
          "the feedback CSV (t_capture,t_arrival,length_mm,angle_deg)")
      ->type_name("CSV");
  addText(*app, "--out", args->out, "the calibration YAML to write")->type_name("YML");
  addText(*app, "--calibration", args->calibration,
          "the nominal calibration: the detectors' search region and the fit's start (default: the line "
          "whose tip advances with the feedback length across the frames, the start estimated from it)")
      ->type_name("YML");
  addFloat(*app, "--fps", args->fps, "frame rate for the frames' capture times (image sequences)")
      ->type_name("N");
  addText(*app, "--timestamps", args->timestamps,
          "the frames' capture times: a CSV with a column t in seconds, one row per frame")
      ->type_name("CSV");
  addText(*app, "--detector", args->detector, "the tip detector with --calibration: hough or ransac")
      ->type_name("NAME");
  addFloat(*app, "--entry-row", args->entryRow,
           "the skin row in pixels (default: the largest rise of the row mean in the first frame's top half)")
      ->type_name("PX");
  addInt(*app, "--min-detections", args->minDetections, "fewest usable detections to fit")->type_name("N");
  app->add_flag("--json", args->json, "print the summary as one JSON object");
  app->add_flag("--quiet", args->quiet, "no progress on stderr");
  return {app, [args] { return runCalibrateNeedle(*args); }};
}

}  // namespace strand::cli
