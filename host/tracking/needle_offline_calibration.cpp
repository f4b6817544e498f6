#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "strand/error.hpp"
#include "strand/tracking/needle/feedback_interpolation.hpp"
#include "strand/tracking/needle/offline_calibration.hpp"

namespace strand::tracking::needle {
namespace {

constexpr double kDegree = std::numbers::pi / 180.0;

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

std::string count(int n, const char* what) {
  return std::to_string(n) + " " + what + (n == 1 ? "" : "s");
}

}  // namespace

const char* toString(CalibrationDetector detector) {
  return detector == CalibrationDetector::Hough ? "hough" : "ransac";
}

CalibrationDetector parseCalibrationDetector(const std::string& text, const std::string& option) {
  if (text == "hough") return CalibrationDetector::Hough;
  if (text == "ransac") return CalibrationDetector::Ransac;
  throw Error(ErrorCode::InvalidArgument, option, "expected hough or ransac, got '" + text + "'");
}

void OfflineCalibrationOptions::validate() const {
  hough.validate();
  ransac.validate();
  fit.validate();
  search.validate();
  require(std::isfinite(minConfidence) && minConfidence >= 0 && minConfidence <= 1,
          ErrorCode::InvalidArgument, "offlineCalibration.minConfidence", "must be in [0, 1]");
  require(std::isfinite(minDepth) && minDepth >= 0, ErrorCode::InvalidArgument, "offlineCalibration.minDepth",
          "must be >= 0 px");
  require(std::isfinite(minAngleSweepDeg) && minAngleSweepDeg >= 0, ErrorCode::InvalidArgument,
          "offlineCalibration.minAngleSweepDeg", "must be >= 0 degrees");
  require(minDetections >= 8, ErrorCode::InvalidArgument, "offlineCalibration.minDetections",
          "must be >= 8 (the fit's minimum)");
}

double estimateEntryRow(const cv::Mat& grey) {
  require(!grey.empty() && grey.type() == CV_8UC1 && grey.rows >= 4, ErrorCode::InvalidImage, "entry row",
          "needs a CV_8UC1 frame of at least 4 rows");
  cv::Mat rowMeans;
  cv::reduce(grey, rowMeans, 1, cv::REDUCE_AVG, CV_64F);
  int best = 1;
  double rise = -1e300;
  for (int r = 1; r <= grey.rows / 2; ++r) {
    const double d = rowMeans.at<double>(r) - rowMeans.at<double>(r - 1);
    if (d > rise) {
      rise = d;
      best = r;
    }
  }
  return best;
}

KinematicParams initialParamsFromDetections(const std::vector<CalibrationSample>& samples,
                                            const std::vector<double>& imageAnglesRad) {
  require(samples.size() >= 3 && samples.size() == imageAnglesRad.size(), ErrorCode::InvalidArgument,
          "initial kinematics", "needs at least 3 detections with their angles");
  KinematicParams p;
  // θ_off: the mean of φ − θ, the angles' difference wrapped near zero.
  double sum = 0.0;
  for (std::size_t i = 0; i < samples.size(); ++i)
    sum += wrapAngle(imageAnglesRad[i] - samples[i].feedback.angle_deg * kDegree);
  p.theta_off = sum / static_cast<double>(samples.size()) / kDegree;
  // tip_i = c + p_l l_i u_i with l_off = 0: over a short angle sweep the
  // centre along the needle and l_off are one unknown, so the centre takes
  // it. Linear in (c_x, c_y, p_l).
  const auto n = static_cast<Eigen::Index>(samples.size());
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(2 * n, 3);
  Eigen::VectorXd b(2 * n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const auto& s = samples[static_cast<std::size_t>(i)];
    const double phi = (s.feedback.angle_deg + p.theta_off) * kDegree;
    const Eigen::Vector2d u(std::cos(phi), std::sin(phi));
    for (int k = 0; k < 2; ++k) {
      a(2 * i + k, k) = 1.0;
      a(2 * i + k, 2) = s.feedback.length_mm * u[k];
      b[2 * i + k] = s.tip[k];
    }
  }
  const Eigen::Vector3d x = a.colPivHouseholderQr().solve(b);
  p.x_off = -x[0];
  p.y_off = -x[1];
  p.p_l = x[2];
  p.l_off = 0.0;
  require(x.allFinite() && p.p_l > 0, ErrorCode::InvalidArgument, "initial kinematics",
          "the detected tips do not move out with the actuator's length (p_l " + std::to_string(p.p_l) +
              " px/mm); give --calibration");
  p.validate();
  return p;
}

OfflineKinematicCalibrator::OfflineKinematicCalibrator(std::vector<FeedbackSample> stream,
                                                       std::optional<KinematicParams> nominal,
                                                       std::optional<double> entryRow,
                                                       const OfflineCalibrationOptions& options)
    : stream_(std::move(stream)), nominal_(nominal), entryRow_(entryRow), options_(options) {
  options_.validate();
  require(!stream_.empty(), ErrorCode::InvalidArgument, "kinematics", "the feedback stream is empty");
  for (std::size_t i = 1; i < stream_.size(); ++i)
    require(stream_[i].tCapture > stream_[i - 1].tCapture, ErrorCode::InvalidArgument, "kinematics",
            "capture times not increasing at sample " + std::to_string(i));
  if (nominal_) nominal_->validate();
  if (entryRow_)
    require(std::isfinite(*entryRow_) && *entryRow_ >= 0, ErrorCode::InvalidArgument, "entry row",
            "must be a finite row >= 0");
}

void OfflineKinematicCalibrator::addFrame(int index, double t, const cv::Mat& grey) {
  require(!grey.empty() && grey.type() == CV_8UC1, ErrorCode::InvalidImage, "frame " + std::to_string(index),
          "the calibration takes 8-bit grey frames");
  require(std::isfinite(t), ErrorCode::InvalidArgument, "frame " + std::to_string(index),
          "capture time is not finite");
  if (frames_.empty()) {
    size_ = grey.size();
    if (!entryRow_) entryRow_ = estimateEntryRow(grey);
    require(*entryRow_ < grey.rows - 1, ErrorCode::InvalidArgument, "entry row",
            std::to_string(*entryRow_) + " is not above the frame's last row (" + std::to_string(grey.rows) +
                " rows)");
  } else {
    require(grey.size() == size_, ErrorCode::InvalidImage, "frame " + std::to_string(index),
            "frames of different sizes: " + std::to_string(grey.cols) + "x" + std::to_string(grey.rows) +
                " after " + std::to_string(size_.width) + "x" + std::to_string(size_.height));
    require(
        t > lastT_, ErrorCode::InvalidArgument, "frame " + std::to_string(index),
        "capture times not increasing (" + std::to_string(t) + " s after " + std::to_string(lastT_) + " s)");
  }
  lastT_ = t;

  OfflineFrame out;
  out.frame = index;
  out.t = t;
  const std::optional<ActuatorFeedback> feedback = feedbackAtTime(stream_, t);
  out.inTime = feedback.has_value();
  const double entryRow = *entryRow_;
  if (feedback && !nominal_) {
    // Detected in finish(), across all frames.
    kept_.push_back(grey.clone());
    keptFeedback_.push_back(*feedback);
    keptFrame_.push_back(frames_.size());
    out.detection = noDetection("search", "no candidate near the line that advances with the length");
  } else if (feedback) {
    const NeedleLine reference = kinematicLine(*nominal_, *feedback, entryRow);
    if (reference.length > 1.0) {
      NeedleDetection d = detectNeedleHough(grey, previous_, reference, options_.hough);
      if (options_.detector == CalibrationDetector::Ransac)
        d = detectNeedleWeightedRansac(grey, previous_, reference, previousShaft_, d, options_.ransac);
      out.detection = d;
      if (d.ok) {
        out.confidence = detectionConfidence(d.line(), reference);
        out.used = out.confidence >= options_.minConfidence && d.tip.y() >= entryRow + options_.minDepth;
        previousShaft_ = d.shaft;
      } else {
        previousShaft_.clear();
      }
    } else {
      out.detection =
          noDetection(toString(options_.detector), "the reference tip is not below the entry row");
    }
    if (out.used) {
      samples_.push_back({*feedback, out.detection.tip});
      sampleAngles_.push_back(out.detection.angle);
      sampleFrames_.push_back(index);
    }
  }
  previous_ = grey.clone();
  frames_.push_back(std::move(out));
}

OfflineCalibrationResult OfflineKinematicCalibrator::finish() const {
  require(!frames_.empty(), ErrorCode::InvalidArgument, "calibration", "no frames");
  OfflineCalibrationResult r;
  r.frames = frames_;
  r.framesRead = static_cast<int>(frames_.size());
  for (const OfflineFrame& f : frames_) r.framesInTime += f.inTime ? 1 : 0;
  require(r.framesInTime > 0, ErrorCode::InvalidArgument, "kinematics",
          "the stream (capture times " + std::to_string(stream_.front().tCapture) + ".." +
              std::to_string(stream_.back().tCapture) + " s) does not overlap the frames (" +
              std::to_string(frames_.front().t) + ".." + std::to_string(frames_.back().t) + " s)");
  std::vector<CalibrationSample> samples = samples_;
  std::vector<double> angles = sampleAngles_;
  std::vector<int> sampleFrames = sampleFrames_;
  std::string searchFailure;
  if (!nominal_) {
    const InsertionSearchResult s =
        searchInsertion(kept_, keptFeedback_, *entryRow_, options_.minDetections, options_.search);
    if (!s.found)
      searchFailure = "; no needle found: " + s.reason;
    else
      searchFailure = "; the insertion search's line has " + std::to_string(s.votes) +
                      " tips, too few of them below the skin";
    for (std::size_t j = 0; s.found && j < kept_.size(); ++j) {
      if (!s.tips[j]) continue;
      OfflineFrame& f = r.frames[keptFrame_[j]];
      const Eigen::Vector2d tip = *s.tips[j];
      const double phi = keptFeedback_[j].angle_deg * kDegree + s.thetaOffRad;
      const Eigen::Vector2d u(std::cos(phi), std::sin(phi));
      // The entry where the model's axis through the tip crosses the skin row.
      const Eigen::Vector2d entry = std::abs(u.y()) > 1e-6
                                        ? Eigen::Vector2d(tip - u * ((tip.y() - *entryRow_) / u.y()))
                                        : Eigen::Vector2d(tip.x(), *entryRow_);
      // A tip at the skin is where the shaft and the skin line merge.
      if (tip.y() < *entryRow_ + options_.minDepth || (tip - entry).norm() < 1.0) continue;
      f.detection = straightDetection("search", entry, tip);
      f.confidence = 1.0;
      f.used = true;
      samples.push_back({keptFeedback_[j], tip});
      angles.push_back(phi);
      sampleFrames.push_back(f.frame);
    }
  }
  for (const OfflineFrame& f : r.frames) r.detected += f.detection.ok ? 1 : 0;
  r.used = static_cast<int>(samples.size());
  require(r.used >= options_.minDetections, ErrorCode::InvalidArgument, "calibration",
          "too few usable detections: " + std::to_string(r.used) + " of " + count(r.framesRead, "frame") +
              " (" + std::to_string(r.framesInTime) + " with kinematics, " + std::to_string(r.detected) +
              " detected), needs " + std::to_string(options_.minDetections) + searchFailure);
  r.entryRow = *entryRow_;
  r.samples = samples;
  r.sampleFrames = sampleFrames;
  r.fromNominal = nominal_.has_value();
  r.initial = nominal_ ? *nominal_ : initialParamsFromDetections(samples, angles);
  std::vector<double> initialResiduals;
  double sum = 0.0;
  for (const CalibrationSample& s : samples) {
    initialResiduals.push_back((forwardKinematics(r.initial, s.feedback) - s.tip).norm());
    sum += initialResiduals.back() * initialResiduals.back();
  }
  r.initialRms = std::sqrt(sum / static_cast<double>(samples.size()));
  r.initialMedian = median(initialResiduals);
  double lo = 1e300, hi = -1e300;
  for (const CalibrationSample& s : samples) {
    lo = std::min(lo, s.feedback.angle_deg);
    hi = std::max(hi, s.feedback.angle_deg);
  }
  r.angleSweepDeg = hi - lo;
  CalibrationOptions fit = options_.fit;
  if (options_.chooseFree) {
    // Order of KinematicParams::names(): p_l l_off p_theta theta_off x_scale y_scale x_off y_off.
    if (r.angleSweepDeg >= options_.minAngleSweepDeg)
      fit.free = {true, true, true, true, false, true, true, true};
    else
      fit.free = {!nominal_, false, false, true, false, false, true, true};
  }
  for (int i = 0; i < KinematicParams::kCount; ++i)
    if (fit.free[static_cast<std::size_t>(i)]) r.fitted.emplace_back(KinematicParams::names()[i]);
  r.fit = calibrateKinematics(samples, r.initial, fit);
  return r;
}

}  // namespace strand::tracking::needle
