// Offline calibration of the needle kinematics from a recorded insertion
// (Chen §4.1.1, Eq. 4.3): each frame is matched to the actuator feedback at
// its capture time, the needle tip is detected in it (Hough or weighted
// RANSAC), the confident detections are kept and the eight parameters are
// fitted robustly to them (calibrateKinematics).
//
// Search region: with a nominal calibration, each frame's detector searches
// around the nominal kinematic line (the region, angle and entry tests of
// the detector). Without one, the frames are kept and finish() finds the
// needle as the line whose tip advances with the feedback length across
// them (searchInsertion, insertion_search.hpp); its tips are the samples and
// the fit starts from the linear estimate of the centre of rotation and p_l
// (initialParamsFromDetections).
#pragma once

#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "strand/tracking/needle/hough_detector.hpp"
#include "strand/tracking/needle/insertion_search.hpp"
#include "strand/tracking/needle/kinematics.hpp"
#include "strand/tracking/needle/kinematics_calibration.hpp"
#include "strand/tracking/needle/kinematics_io.hpp"
#include "strand/tracking/needle/needle_detection.hpp"
#include "strand/tracking/needle/weighted_ransac_detector.hpp"

namespace strand::tracking::needle {

enum class CalibrationDetector { Hough, Ransac };
const char* toString(CalibrationDetector detector);
// "hough" or "ransac"; InvalidArgument naming `option` otherwise.
CalibrationDetector parseCalibrationDetector(const std::string& text, const std::string& option);

struct OfflineCalibrationOptions {
  CalibrationDetector detector = CalibrationDetector::Hough;
  HoughOptions hough;
  WeightedRansacOptions ransac;
  CalibrationOptions fit;
  InsertionSearchOptions search;  // without a nominal calibration
  // With chooseFree, finish() picks fit.free from the data: every parameter
  // but x_scale when the used samples' feedback angles span at least
  // minAngleSweepDeg; otherwise, with a nominal calibration, theta_off,
  // x_off and y_off (the mounting errors), and without one also p_l. A
  // short sweep cannot tell p_θ from θ_off, the scales from p_l, nor the
  // centre of rotation along the needle from l_off (held at its start).
  bool chooseFree = true;
  double minAngleSweepDeg = 10.0;
  // With a nominal calibration, a detection is kept when the IoU of its box
  // with the nominal line's box (detectionConfidence) is at least this.
  double minConfidence = 0.3;
  // ... and its tip lies at least this far below the entry row (a tip at
  // the skin is where the shaft and the skin line merge).
  double minDepth = 5.0;  // px
  // Fewer kept detections than this is an error: seven free parameters need
  // well more than the fit's minimum of 8.
  int minDetections = 12;
  // InvalidArgument naming the field.
  void validate() const;
};

// One frame's outcome, for the summary and --json.
struct OfflineFrame {
  int frame = 0;
  double t = 0.0;         // capture time, s
  bool inTime = false;    // inside the kinematics stream's capture times
  bool used = false;      // kept as a calibration sample
  double confidence = 0;  // IoU with the nominal box; 1 without a nominal calibration
  // Without a nominal calibration the detection is the insertion search's
  // ("search"), filled in by finish().
  NeedleDetection detection;
};

struct OfflineCalibrationResult {
  KinematicCalibration fit;
  KinematicParams initial;          // the nominal calibration, or the estimate from the detections
  std::vector<std::string> fitted;  // the names of the parameters the fit moved
  double angleSweepDeg = 0.0;       // max - min feedback angle over the samples
  bool fromNominal = false;
  double entryRow = 0.0;  // px
  std::vector<CalibrationSample> samples;
  std::vector<int> sampleFrames;  // the frame of each sample
  int framesRead = 0, framesInTime = 0, detected = 0, used = 0;
  // The initial parameters' residuals on the same samples: what the fit improved on.
  double initialRms = 0.0, initialMedian = 0.0;  // px
  std::vector<OfflineFrame> frames;
};

// The skin line: the row of the largest rise of the mean grey level from
// one row to the next in the top half of the frame (dark gel above, bright
// skin below), as the detectors' entry row. InvalidImage for a frame that is
// not CV_8UC1 or has fewer than 4 rows.
double estimateEntryRow(const cv::Mat& grey);

// The start of the fit without a nominal calibration: p_θ = 1 and θ_off the
// mean of (detected image angle − feedback angle), unit scales, l_off = 0
// (the centre absorbs it), then the centre of rotation and p_l by linear
// least squares on tip = centre + p_l·l·(cos φ, sin φ). InvalidArgument with fewer
// than 3 samples or when the estimate is not a valid parameter set.
KinematicParams initialParamsFromDetections(const std::vector<CalibrationSample>& samples,
                                            const std::vector<double>& imageAnglesRad);

class OfflineKinematicCalibrator {
 public:
  // `stream`: the feedback (readFeedbackCsv); `nominal`: the search region
  // and start of the fit, when given; `entryRow`: the skin row, else
  // estimateEntryRow of the first frame.
  OfflineKinematicCalibrator(std::vector<FeedbackSample> stream, std::optional<KinematicParams> nominal,
                             std::optional<double> entryRow, const OfflineCalibrationOptions& options = {});

  // One frame (CV_8UC1) captured at t seconds on the stream's clock, in
  // capture order. InvalidImage when its size differs from the first
  // frame's, InvalidArgument for times that do not increase.
  void addFrame(int index, double t, const cv::Mat& grey);

  // The fit. InvalidArgument when no frame was added, when no frame lies
  // inside the stream's time span, or with fewer than minDetections usable
  // detections (the message gives the counts).
  OfflineCalibrationResult finish() const;

 private:
  std::vector<FeedbackSample> stream_;
  std::optional<KinematicParams> nominal_;
  std::optional<double> entryRow_;
  OfflineCalibrationOptions options_;
  cv::Size size_;
  cv::Mat previous_;
  std::vector<Eigen::Vector2d> previousShaft_;
  double lastT_ = 0.0;
  std::vector<OfflineFrame> frames_;
  std::vector<CalibrationSample> samples_;
  std::vector<double> sampleAngles_;
  std::vector<int> sampleFrames_;
  // Without a nominal calibration: the in-time frames, for the search.
  std::vector<cv::Mat> kept_;
  std::vector<ActuatorFeedback> keptFeedback_;
  std::vector<std::size_t> keptFrame_;  // index into frames_
};

}  // namespace strand::tracking::needle
