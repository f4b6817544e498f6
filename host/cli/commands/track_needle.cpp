// strand track-needle --frames F --kinematics kin.csv --calibration kin.yml
// --out track.jsonl [options]: the fused needle tracker of Chen §4.1.4
// (tracking/needle/needle_tracker.hpp) over a frame stream and its
// kinematics stream, one JSON object per frame (docs/needle-tracking.md).
#include <cmath>
#include <cstdio>
#include <fstream>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "strand/cli/commands.hpp"
#include "strand/cli/progress.hpp"
#include "strand/error.hpp"
#include "strand/io/checked_file.hpp"
#include "strand/io/convert.hpp"
#include "strand/io/frame_source.hpp"
#include "strand/io/json.hpp"
#include "strand/io/picture_sink.hpp"
#include "strand/tracking/needle/kinematics_io.hpp"
#include "strand/tracking/needle/needle_tracker.hpp"

namespace strand::cli {
namespace {

using namespace tracking::needle;

struct TrackNeedleArgs {
  std::optional<std::string> frames, kinematics, calibration, out, timestamps, overlay, published;
  std::optional<float> fps, pixelPitch, entryRow;
  std::string detectors = "hough,ransac,flow,kinematics";
  DeviceRequest device;
  bool noOnlineCorrection = false, json = false, quiet = false, tolerateFaults = false;
  double rate = 100.0;
  double detectionDelay = NeedleTrackerOptions{}.detectionDelay;
  double arrivalJitter = 0.0;
  int seed = 1;
};

io::Json vec(const Eigen::Vector2d& v) {
  return io::Json::array({v.x(), v.y()});
}

io::Json matrix(const Eigen::MatrixXd& m) {
  io::Json rows = io::Json::array();
  for (int r = 0; r < m.rows(); ++r) {
    io::Json row = io::Json::array();
    for (int c = 0; c < m.cols(); ++c) row.push_back(m(r, c));
    rows.push_back(std::move(row));
  }
  return rows;
}

double degrees(double radians) {
  return radians * 180.0 / 3.14159265358979323846;
}

NeedleTrackerOptions trackerOptions(const TrackNeedleArgs& args) {
  NeedleTrackerOptions o;
  o.hough = o.ransac = o.flow = o.kinematics = false;
  std::stringstream ss(args.detectors);
  std::string name;
  int count = 0;
  while (std::getline(ss, name, ',')) {
    switch (needleSourceFromString(name, "--detectors")) {
      case NeedleSource::Hough:
        o.hough = true;
        break;
      case NeedleSource::Ransac:
        o.ransac = true;
        break;
      case NeedleSource::Flow:
        o.flow = true;
        break;
      case NeedleSource::Kinematics:
        o.kinematics = true;
        break;
    }
    ++count;
  }
  require(count > 0, ErrorCode::InvalidArgument, "--detectors",
          "name at least one of hough, ransac, flow, kinematics");
  o.onlineCorrection = !args.noOnlineCorrection;
  require(std::isfinite(args.rate) && args.rate > 0, ErrorCode::InvalidArgument, "--rate",
          "must be > 0 Hz, got " + io::Json(args.rate).dump());
  o.publishRate = args.rate;
  if (args.entryRow) {
    require(std::isfinite(*args.entryRow) && *args.entryRow >= 0, ErrorCode::InvalidArgument, "--entry-row",
            "must be >= 0 px");
    o.entryRow = *args.entryRow;
  }
  require(std::isfinite(args.detectionDelay) && args.detectionDelay >= 0, ErrorCode::InvalidArgument,
          "--detection-delay", "must be >= 0 s");
  require(std::isfinite(args.arrivalJitter) && args.arrivalJitter >= 0, ErrorCode::InvalidArgument,
          "--arrival-jitter", "must be >= 0 s");
  require(args.seed >= 0, ErrorCode::InvalidArgument, "--seed", "must be non-negative");
  o.detectionDelay = args.detectionDelay;
  o.arrivalJitter = args.arrivalJitter;
  o.seed = static_cast<std::uint32_t>(args.seed);
  o.validate();
  return o;
}

io::Json paramsJson(const KinematicParams& p) {
  io::Json j = io::Json::object();
  const auto v = p.toVector();
  for (int i = 0; i < KinematicParams::kCount; ++i) j[KinematicParams::names()[i]] = v[i];
  return j;
}

io::Json frameRecord(const TrackedNeedleFrame& f) {
  io::Json j;
  j["frame"] = f.frame;
  j["t"] = f.t;
  j["ok"] = f.ok;
  if (f.ok) {
    const TipEstimate tip = f.fused.tip();
    j["tip"] = vec(tip.tip);
    j["entry"] = vec(f.fusedLine.entry);
    j["angle_deg"] = degrees(f.fusedLine.angle);
    j["length_px"] = f.fusedLine.length;
    j["speed_px_s"] = f.fused.x[kSpeed];
    io::Json cov;
    cov["tip"] = matrix(tip.covariance);
    cov["entry"] = matrix(f.fused.P.topLeftCorner<2, 2>());
    cov["angle_deg2"] = f.fused.P(kAngle, kAngle) * degrees(1.0) * degrees(1.0);
    cov["length_px2"] = f.fused.P(kLength, kLength);
    cov["state"] = matrix(f.fused.P);  // [p_x, p_y, θ (rad), l, v]
    j["covariance"] = std::move(cov);
  }
  io::Json detectors = io::Json::object();
  for (const auto& [source, r] : f.sources) {
    io::Json d;
    d["ok"] = r.detection.ok;
    if (r.detection.ok) {
      d["tip"] = vec(r.detection.tip);
      d["entry"] = vec(r.detection.entry);
      d["angle_deg"] = degrees(r.detection.angle);
    } else {
      d["reason"] = r.detection.reason;
    }
    d["confidence"] = r.confidence;
    if (source == NeedleSource::Ransac) d["fell_back"] = r.detection.fellBack;
    detectors[toString(source)] = std::move(d);
  }
  j["detectors"] = std::move(detectors);
  j["params"] = paramsJson(f.params);
  io::Json ms = io::Json::object();
  for (const auto& [stage, v] : f.ms) ms[stage] = v;
  j["ms"] = std::move(ms);
  j["faults"] = f.faults;  // empty for a clean frame
  if (f.droppedBefore > 0) j["dropped_before"] = f.droppedBefore;
  if (f.badFeedbackRows > 0) j["bad_kinematics_rows"] = f.badFeedbackRows;
  return j;
}

io::Json publishedRecord(const Estimate& e) {
  const NeedleLine line = e.line();
  const TipEstimate tip = e.tip();
  io::Json j;
  j["t"] = e.t;
  j["tip"] = vec(tip.tip);
  j["entry"] = vec(line.entry);
  j["angle_deg"] = degrees(line.angle);
  j["length_px"] = line.length;
  j["speed_px_s"] = e.x[kSpeed];
  j["tip_covariance"] = matrix(tip.covariance);
  return j;
}

// The fused needle (red) over every detector: kinematics blue, Hough green,
// RANSAC yellow (its curve), flow magenta.
cv::Mat overlayPicture(const cv::Mat& grey, const TrackedNeedleFrame& f) {
  cv::Mat bgr;
  cv::cvtColor(grey, bgr, cv::COLOR_GRAY2BGR);
  const auto pt = [](const Eigen::Vector2d& p) { return cv::Point(cvRound(p.x()), cvRound(p.y())); };
  const std::map<NeedleSource, cv::Scalar> colours{{NeedleSource::Kinematics, {255, 128, 0}},
                                                   {NeedleSource::Hough, {0, 200, 0}},
                                                   {NeedleSource::Ransac, {0, 220, 220}},
                                                   {NeedleSource::Flow, {220, 0, 220}}};
  for (const auto& [source, r] : f.sources) {
    if (!r.detection.ok) continue;
    const cv::Scalar c = colours.at(source);
    const auto& shaft = r.detection.shaft;
    if (shaft.size() >= 2) {
      for (std::size_t i = 1; i < shaft.size(); ++i) cv::line(bgr, pt(shaft[i - 1]), pt(shaft[i]), c, 1);
    } else {
      cv::line(bgr, pt(r.detection.entry), pt(r.detection.tip), c, 1);
    }
    cv::circle(bgr, pt(r.detection.tip), 2, c, 1);
  }
  if (f.ok) {
    const cv::Scalar red(0, 0, 255);
    cv::line(bgr, pt(f.fusedLine.entry), pt(f.fusedLine.tip()), red, 1);
    cv::circle(bgr, pt(f.fusedLine.tip()), 4, red, 1);
    cv::drawMarker(bgr, pt(f.fusedLine.entry), red, cv::MARKER_CROSS, 8, 1);
  }
  return bgr;
}

// The frame as 8-bit grey, what the detectors take.
cv::Mat grey8(const io::Frame& frame) {
  if (frame.image.type() == CV_8UC1) return frame.image;
  cv::Mat out;
  io::toMat(frame.grey()).convertTo(out, CV_8U, 255.0);
  return out;
}

int runTrackNeedle(const TrackNeedleArgs& args) {
  require(args.frames.has_value(), ErrorCode::InvalidArgument, "--frames",
          "the frames are required: a glob of images, a folder or a video");
  require(args.kinematics.has_value(), ErrorCode::InvalidArgument, "--kinematics",
          "the feedback CSV (t_capture,t_arrival,length_mm,angle_deg) is required");
  require(args.calibration.has_value(), ErrorCode::InvalidArgument, "--calibration",
          "the calibration YAML is required");
  require(args.out.has_value(), ErrorCode::InvalidArgument, "--out", "the output track (JSONL) is required");
  require(!(args.fps && args.timestamps), ErrorCode::InvalidArgument, "--timestamps",
          "give either --fps or --timestamps, not both");
  if (args.fps)
    require(std::isfinite(*args.fps) && *args.fps > 0, ErrorCode::InvalidArgument, "--fps", "must be > 0");
  std::optional<double> pitch;
  if (args.pixelPitch) {
    pitch = io::jsonFloat(*args.pixelPitch);
    require(std::isfinite(*pitch) && *pitch > 0, ErrorCode::InvalidArgument, "--pixel-pitch",
            "must be > 0 mm per pixel, got " + io::Json(*pitch).dump());
  }
  const NeedleTrackerOptions options = trackerOptions(args);
  const KinematicParams calibration = readKinematicParams(*args.calibration);
  const RowFaults rowFaults = args.tolerateFaults ? RowFaults::Keep : RowFaults::Refuse;
  std::vector<FeedbackSample> feedback = readFeedbackCsv(*args.kinematics, rowFaults);
  const std::vector<double> timestamps =
      args.timestamps ? readFrameTimesCsv(*args.timestamps, rowFaults) : std::vector<double>{};

  io::SourceOptions so;
  if (args.fps) so.fps = *args.fps;
  auto frameSource = io::openSource(*args.frames, so);
  std::ofstream out(*args.out);
  require(out.good(), ErrorCode::Io, *args.out, "cannot write");
  std::ofstream published;
  if (args.published) {
    published.open(*args.published);
    require(published.good(), ErrorCode::Io, *args.published, "cannot write");
  }
  std::unique_ptr<io::PictureSink> overlay;
  if (args.overlay)
    overlay = io::openPictureSink(*args.overlay, frameSource->info().fps, "needle", "--overlay");
  std::unique_ptr<Backend> backend;
  if (options.flow) backend = openBackend(args.device);
  NeedleTracker tracker(calibration, std::move(feedback), options, backend.get());

  Progress progress(stderr, Progress::modeForStderr(args.quiet), "track-needle", frameSource->info().frames,
                    Progress::steadyClock());
  const auto clock = Progress::steadyClock();
  const double start = clock();
  std::map<std::string, double> stageMs;
  int done = 0, fusedOk = 0;
  while (auto frame = frameSource->next()) {
    double t = frame->timestampMs / 1000.0;
    if (args.timestamps) {
      require(
          static_cast<std::size_t>(done) < timestamps.size(), ErrorCode::InvalidArgument, "--timestamps",
          *args.timestamps + " has " + std::to_string(timestamps.size()) + " rows, fewer than the frames");
      t = timestamps[static_cast<std::size_t>(done)];
    }
    const cv::Mat grey = grey8(*frame);
    const TrackedNeedleFrame f = tracker.process(frame->index, t, grey);
    out << io::dumpJson(frameRecord(f)) << "\n";
    if (published)
      for (const Estimate& e : f.published) published << io::dumpJson(publishedRecord(e)) << "\n";
    if (overlay) overlay->write(overlayPicture(grey, f), frame->index);
    for (const auto& [stage, ms] : f.ms) stageMs[stage] += ms;
    fusedOk += f.ok ? 1 : 0;
    progress.update(++done);
  }
  progress.finish(done);
  if (overlay) overlay->close();
  out.close();
  require(!out.fail(), ErrorCode::Io, *args.out, "write failed");
  if (published) {
    published.close();
    require(!published.fail(), ErrorCode::Io, *args.published, "write failed");
  }
  const double seconds = clock() - start;
  const NeedleTrackerSummary s = tracker.summary();
  const double fps = seconds > 0 ? done / seconds : 0.0;
  // Over the frames the detectors ran on (not those skipped for a time fault).
  const auto dropout = [&](NeedleSource source) {
    return s.frames > 0 ? 100.0 * (s.frames - s.okFrames.at(source)) / s.frames : 0.0;
  };
  io::Json faults = io::Json::object();
  for (const auto& [name, count] : s.faults) faults[name] = count;
  if (args.json) {
    io::Json j;
    j["frames"] = done;
    j["fused_ok"] = fusedOk;
    j["fps"] = fps;
    if (pitch) j["pixel_pitch_mm"] = *pitch;
    io::Json detectors = io::Json::object();
    for (const auto& [source, r] : s.okFrames) {
      if (!tracker.options().kinematics && source == NeedleSource::Kinematics) continue;
      io::Json d;
      d["dropout_percent"] = dropout(source);
      d["gate_rejections"] = s.rejected.at(source);
      detectors[toString(source)] = std::move(d);
    }
    j["detectors"] = std::move(detectors);
    j["too_old"] = s.tooOld;
    j["rewinds"] = s.rewinds;
    j["corrections"] = s.corrections;
    j["faults"] = faults;  // frames reporting each fault
    j["skipped_frames"] = s.skippedFrames;
    j["dropped_frames"] = s.droppedFrames;
    j["bad_kinematics_rows"] = s.badFeedbackRows;
    j["params"] = paramsJson(tracker.params());
    io::Json ms = io::Json::object();
    for (const auto& [stage, v] : stageMs) ms[stage] = done > 0 ? v / done : 0.0;
    j["ms_per_frame"] = std::move(ms);
    j["track"] = *args.out;
    std::printf("%s\n", io::dumpJson(j).c_str());
    return 0;
  }
  std::printf("%s: %d frames, %.2f frames/s, fused estimate in %d -> %s\n", args.frames->c_str(), done, fps,
              fusedOk, args.out->c_str());
  const NeedleTrackerOptions& o = tracker.options();
  const std::map<NeedleSource, bool> enabled{{NeedleSource::Hough, o.hough},
                                             {NeedleSource::Ransac, o.ransac},
                                             {NeedleSource::Flow, o.flow},
                                             {NeedleSource::Kinematics, o.kinematics}};
  for (const auto& [source, on] : enabled) {
    if (!on) continue;
    std::printf("  %-10s dropout %5.1f%%, gate rejections %zu, %.1f ms/frame\n", toString(source),
                dropout(source), s.rejected.at(source), done > 0 ? stageMs[toString(source)] / done : 0.0);
  }
  std::printf(
      "  filter: %zu measurements applied, %zu rewinds, %zu dropped as too old; %zu kinematic refits\n",
      s.applied, s.rewinds, s.tooOld, s.corrections);
  if (!s.faults.empty()) {
    std::printf("  faults (frames):");
    for (const auto& [name, count] : s.faults) std::printf(" %s %d", name.c_str(), count);
    std::printf("; %d frames skipped, %d dropped, %d kinematics rows skipped\n", s.skippedFrames,
                s.droppedFrames, s.badFeedbackRows);
  }
  const KinematicParams& p = tracker.params();
  std::printf("  kinematics now: x_off %.2f y_off %.2f l_off %.2f theta_off %.3f\n", p.x_off, p.y_off,
              p.l_off, p.theta_off);
  return 0;
}

}  // namespace

Command addTrackNeedle(CLI::App& strand) {
  CLI::App* app = strand.add_subcommand(
      "track-needle", "the fused needle tracker (Chen 4.1.4): kinematics, Hough, RANSAC and flow in an EKF");
  auto args = std::make_shared<TrackNeedleArgs>();
  addText(*app, "--frames", args->frames, "the ultrasound frames: a glob of images, a folder or a video")
      ->type_name("F");
  addText(*app, "--kinematics", args->kinematics, "the feedback CSV: t_capture,t_arrival,length_mm,angle_deg")
      ->type_name("KIN.csv");
  addText(*app, "--calibration", args->calibration,
          "the kinematic calibration (YAML: p_l, l_off, p_theta, theta_off, x_scale, y_scale, x_off, y_off)")
      ->type_name("KIN.yml");
  addText(*app, "--out", args->out, "the track: one JSON object per frame")->type_name("TRACK.jsonl");
  addFloat(*app, "--fps", args->fps, "frame times for images (and videos without timestamps)")
      ->type_name("N");
  addText(*app, "--timestamps", args->timestamps,
          "frame times in seconds: a CSV with a column 't', one row per frame")
      ->type_name("TS.csv");
  addFloat(*app, "--pixel-pitch", args->pixelPitch, "mm per pixel (reported with the summary)")
      ->type_name("MM");
  addText(*app, "--detectors", args->detectors, "which estimators feed the filter")
      ->type_name("hough,ransac,flow,kinematics");
  addBackendOptions(*app, args->device);
  app->add_flag("--no-online-correction", args->noOnlineCorrection,
                "keep the calibration fixed (no Eq. 4.6 refit from Hough while it agrees with flow)");
  addFloat(*app, "--rate", args->rate, "the filter's publication rate")->type_name("HZ");
  addText(*app, "--overlay", args->overlay,
          "the fused needle (red) and each detector drawn over each frame: a folder of PNGs or a video")
      ->type_name("DIR");
  addText(*app, "--published", args->published, "also write the fixed-rate published states as JSONL")
      ->type_name("FILE");
  addFloat(*app, "--entry-row", args->entryRow,
           "the skin line in px (default 0.12 x the height, synth-needle's)")
      ->type_name("PX");
  addFloat(*app, "--detection-delay", args->detectionDelay,
           "seconds after its capture a frame's detections reach the filter")
      ->type_name("S");
  addFloat(*app, "--arrival-jitter", args->arrivalJitter,
           "extra uniform delay in [0, S) for every measurement, shuffling the arrival order")
      ->type_name("S");
  addInt(*app, "--seed", args->seed, "seed of --arrival-jitter")->type_name("N");
  app->add_flag("--tolerate-faults", args->tolerateFaults,
                "keep kinematics rows with a non-finite length or angle and frame times that are not finite, "
                "repeat or go back: the tracker skips them and reports them per frame (faults)");
  app->add_flag("--json", args->json, "print the summary as one JSON object");
  app->add_flag("--quiet", args->quiet, "no progress on stderr");
  return {app, [args] { return runTrackNeedle(*args); }};
}

}  // namespace strand::cli
