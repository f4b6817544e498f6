// The fused needle tracker of Chen §4.1.4, end to end: per frame, the
// kinematic estimate from the actuator feedback at the frame's capture time,
// the enabled image detectors (Hough, weighted RANSAC, tissue flow), each
// detection turned into a filter measurement whose R is divided by its
// confidence (IoU of its box with the kinematic box), and every measurement
// delivered to the NeedleFilter at its arrival time, so that late and
// out-of-order ones go through the filter's rewind. While Hough and flow
// agree, the kinematic parameters are corrected online (Eq. 4.6).
//
// Time: kinematics rows arrive at their t_arrival; a frame's image
// detections arrive detectionDelay (+ up to arrivalJitter) after its
// capture. The fused estimate of a frame is the filter's state at its
// capture time once everything captured by then has arrived, i.e. after the
// arrivals up to t + reportLatency(): it does not depend on the arrival
// order.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <opencv2/core.hpp>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "strand/backend.hpp"
#include "strand/tracking/needle/hough_detector.hpp"
#include "strand/tracking/needle/kinematics.hpp"
#include "strand/tracking/needle/kinematics_correction.hpp"
#include "strand/tracking/needle/kinematics_io.hpp"
#include "strand/tracking/needle/needle_filter.hpp"
#include "strand/tracking/needle/needle_flow_detector.hpp"
#include "strand/tracking/needle/weighted_ransac_detector.hpp"

namespace strand::tracking::needle {

// The filter's measurement sources, in the order the track lists them.
enum class NeedleSource { Hough = 0, Ransac = 1, Flow = 2, Kinematics = 3 };
inline constexpr int kNeedleSourceCount = 4;
const char* toString(NeedleSource source);
// "hough", "ransac", "flow", "kinematics"; InvalidArgument naming `what`
// and the accepted names otherwise.
NeedleSource needleSourceFromString(const std::string& name, const std::string& what);

// What each source measures well: the tip (px, isotropic) and the angle
// (degrees). The entry and the length follow from them where the axis
// crosses the entry row, so their errors are correlated with the tip's: a
// line whose entry slides along the row with the tip fixed is not a worse
// tip.
struct SourceNoise {
  double tipSdPx = 2.0;
  double angleSdDeg = 1.5;
};

// R of the measurement [p_x, p_y, θ, l] of `line` (its entry on the entry
// row) from the tip and angle noise: J diag(σ_tip², σ_tip², σ_θ²) Jᵀ with J
// the Jacobian of (entry, θ, l) with respect to (tip, θ), plus 1e-2 px² on
// p_y (the row is fixed) to keep R positive definite. The angle is kept at
// least 5° from the row.
MeasurementCovariance tipAngleCovariance(const NeedleLine& line, const SourceNoise& noise);

// FilterOptions with speedNoise 400 px²/s³ and gateChi2 9.49 (χ² with 4
// dof at 95 %) (NeedleTrackerOptions::filter).
FilterOptions trackerFilterOptions();

struct NeedleTrackerOptions {
  // Which estimators run and feed the filter (all by default).
  bool hough = true, ransac = true, flow = true, kinematics = true;
  bool onlineCorrection = true;  // needs hough and flow: they must agree (§4.1.4)
  // The skin line (px) every line is cut at; nullopt: 0.12 x the frame height
  // (synth-needle's skin line).
  std::optional<double> entryRow;
  double publishRate = 100.0;  // Hz, the filter's fixed-rate publication
  // When a frame's image detections reach the filter after its capture (the
  // processing time of a real system), plus a uniform jitter in
  // [0, arrivalJitter) that also delays the kinematics rows, from `seed`:
  // shuffles the arrival order within that window.
  double detectionDelay = 0.05;  // s
  double arrivalJitter = 0.0;    // s
  std::uint32_t seed = 1;
  // The feedback may start or end this long before or after a frame: the
  // kinematics are held at the nearest row. Beyond it the streams do not
  // overlap (InvalidArgument).
  double maxHoldSeconds = 0.5;
  double confidenceMargin = 10.0;  // px, the boxes' growth for the IoU
  // Per-source measurement noise before the confidence. The kinematics
  // arrive at 100 Hz, several rows per frame, with an error that is a bias
  // rather than noise: kinematicsNoise is that of all the rows of one frame
  // interval together (each row's R is multiplied by their number).
  SourceNoise kinematicsNoise{8.0, 3.0};
  SourceNoise houghNoise{2.0, 1.5};
  SourceNoise ransacNoise{2.0, 1.5};
  SourceNoise flowNoise{4.0, 6.0};
  HoughOptions houghOptions;
  WeightedRansacOptions ransacOptions;
  FlowDetectorParams flowParams;
  // The filter's defaults, but a faster-changing speed: the insertion stops
  // and restarts within a frame or two (the pauses), and a slow speed
  // estimate keeps advancing the tip through them.
  FilterOptions filter = trackerFilterOptions();
  CorrectionOptions correction;
  // Largest latency a frame waits for: detectionDelay + arrivalJitter, and
  // the kinematics' own delays.
  double reportLatency() const { return detectionDelay + arrivalJitter; }
  // InvalidArgument naming the field.
  void validate() const;
};

// One estimator's record at one frame.
struct NeedleSourceRecord {
  NeedleDetection detection;  // the kinematics' own line as an ok detection
  double confidence = 0.0;    // IoU with the kinematic box (1 for the kinematics)
  double ms = 0.0;
};

struct TrackedNeedleFrame {
  int frame = 0;
  double t = 0.0;   // capture time, s
  bool ok = false;  // the filter holds an estimate
  Estimate fused;   // at t
  NeedleLine fusedLine;
  std::map<NeedleSource, NeedleSourceRecord> sources;  // the enabled ones
  KinematicParams params;                              // in use for this frame
  std::map<std::string, double> ms;                    // per stage and "total"
  std::vector<Estimate> published;                     // the fixed-rate samples since the last frame
  // What went wrong with this frame's inputs, in the order found (the names
  // of NeedleFault); empty for a clean frame. The tracker carries on.
  std::vector<std::string> faults;
  int droppedBefore = 0;    // frames missing before this one (index or time gap)
  int badFeedbackRows = 0;  // feedback rows since the previous frame with a non-finite value, skipped
};

// The input faults a frame may report (TrackedNeedleFrame::faults).
namespace needle_fault {
// The capture time is NaN or infinite: the frame is not processed; its
// estimate is the previous frame's.
inline constexpr const char* kTimeNotFinite = "timestamp_not_finite";
// The capture time equals the previous frame's: not processed, the estimate at that time.
inline constexpr const char* kTimeDuplicated = "timestamp_duplicated";
// The capture time is before the previous frame's: not processed, the
// estimate at that time while the filter's history reaches it.
inline constexpr const char* kTimeOutOfOrder = "timestamp_out_of_order";
// Frames are missing before this one (a frame-number gap, or a time gap of
// at least 1.5 of the shortest frame interval so far): the flow detector
// forgets its temporal prior, whose mask is from an older pair.
inline constexpr const char* kFramesDropped = "frames_dropped";
// Feedback rows captured since the previous frame have a non-finite length
// or angle: skipped (no measurement, not interpolated over).
inline constexpr const char* kFeedbackNotFinite = "kinematics_not_finite";
// No valid feedback row within maxHoldSeconds of the frame (the stream
// stopped, or a gap): no kinematic measurement, no online correction; the
// detectors search around the fused estimate instead.
inline constexpr const char* kFeedbackStale = "kinematics_stale";
}  // namespace needle_fault

struct NeedleTrackerSummary {
  int frames = 0;                                // processed (the detectors ran)
  int skippedFrames = 0;                         // not processed: a time fault
  std::map<NeedleSource, int> okFrames;          // frames where the source found the needle
  std::map<NeedleSource, std::size_t> rejected;  // gate rejections
  std::size_t tooOld = 0;                        // measurements dropped as older than the history
  std::size_t rewinds = 0;
  std::size_t applied = 0;
  std::size_t corrections = 0;        // refits of the kinematic parameters
  std::map<std::string, int> faults;  // frames reporting each fault
  int droppedFrames = 0;              // frames missing in all
  int badFeedbackRows = 0;            // feedback rows skipped as non-finite
};

class NeedleTracker {
 public:
  // `backend` runs the flow detector (required when options.flow; it must
  // outlive the tracker). The feedback must be sorted by capture time
  // (readFeedbackCsv guarantees it); rows with a non-finite length or angle
  // are skipped and reported at the frame after them.
  NeedleTracker(const KinematicParams& calibration, std::vector<FeedbackSample> feedback,
                const NeedleTrackerOptions& options, Backend* backend);
  ~NeedleTracker();
  NeedleTracker(const NeedleTracker&) = delete;
  NeedleTracker& operator=(const NeedleTracker&) = delete;

  // One frame (CV_8UC1) captured at t (s, increasing). InvalidImage for a
  // frame of another type or size than the first; InvalidArgument when the
  // first frame lies outside the feedback by more than maxHoldSeconds (the
  // streams do not overlap). Later faults (a time that is not finite, repeats
  // or goes back, dropped frames, non-finite feedback rows, feedback that
  // stops) do not throw: they are reported in the frame's `faults`.
  TrackedNeedleFrame process(int frame, double t, const cv::Mat& grey);

  // The actuator feedback at t, interpolated between the rows around it.
  ActuatorFeedback feedbackAt(double t) const;
  const KinematicParams& params() const;
  const NeedleFilter& filter() const { return filter_; }
  NeedleTrackerSummary summary() const;
  const NeedleTrackerOptions& options() const { return options_; }
  double entryRow() const { return entryRow_; }

 private:
  struct Pending {
    double arrival = 0.0;
    std::uint64_t order = 0;  // ties in arrival: the order they were made
    Measurement m;
  };
  void enqueue(double arrival, const Measurement& m);
  void deliverUntil(double t);
  // The frame whose time does not increase or is not finite: no detection,
  // the estimate at its time (or the previous frame's).
  TrackedNeedleFrame skippedFrame(int frame, double t, const char* fault);
  // The nearest valid feedback row to t is within maxHoldSeconds.
  bool feedbackCovers(double t) const;

  KinematicParams calibration_;
  std::vector<FeedbackSample> feedback_;  // the rows with finite values
  std::vector<double> badFeedbackTimes_;  // capture times of the skipped rows
  std::size_t nextBadFeedback_ = 0;
  NeedleTrackerOptions options_;
  std::unique_ptr<FlowNeedleDetector> flow_;
  std::unique_ptr<KinematicsCorrector> corrector_;
  NeedleFilter filter_;
  FilterPublisher publisher_;
  std::mt19937 rng_;
  std::vector<Pending> pending_;  // a heap on (arrival, order)
  std::uint64_t made_ = 0;
  std::size_t nextFeedback_ = 0;  // the first row not yet turned into a measurement
  double entryRow_ = 0.0;
  bool started_ = false;
  double lastT_ = 0.0;
  int lastFrame_ = 0;
  double shortestInterval_ = 0.0;  // between processed frames; 0 before the second
  cv::Mat previous_;
  std::vector<Eigen::Vector2d> previousShaft_;
  NeedleTrackerSummary summary_;
};

}  // namespace strand::tracking::needle
