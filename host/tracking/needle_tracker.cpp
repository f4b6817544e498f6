#include "strand/tracking/needle/needle_tracker.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numbers>

#include "strand/error.hpp"
#include "strand/tracking/needle/detection_region.hpp"
#include "strand/tracking/needle/feedback_interpolation.hpp"

namespace strand::tracking::needle {
namespace {

using Clock = std::chrono::steady_clock;
double msSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

constexpr double kDegree = std::numbers::pi / 180.0;

// The kinematic estimate as a detection record: always ok.
NeedleDetection kinematicDetection(const NeedleLine& line) {
  NeedleDetection d;
  d.ok = true;
  d.detector = "kinematics";
  d.entry = line.entry;
  d.tip = line.tip();
  d.angle = line.angle;
  d.box = boundingBox(line, 0.0);
  d.shaft = {d.entry, d.tip};
  return d;
}

// The engine's grey image in [0, 1] of an 8-bit frame (the flow detector's input).
Image greyImage(const cv::Mat& grey) {
  Image out(grey.cols, grey.rows, 1);
  for (int y = 0; y < grey.rows; ++y) {
    const std::uint8_t* src = grey.ptr<std::uint8_t>(y);
    float* dst = out.row(y);
    for (int x = 0; x < grey.cols; ++x) dst[x] = static_cast<float>(src[x]) / 255.0f;
  }
  return out;
}

void requireFinitePositive(double v, const char* field) {
  require(std::isfinite(v) && v > 0, ErrorCode::InvalidArgument, field,
          "must be finite and > 0, got " + std::to_string(v));
}

void requireFiniteNonNegative(double v, const char* field) {
  require(std::isfinite(v) && v >= 0, ErrorCode::InvalidArgument, field,
          "must be finite and >= 0, got " + std::to_string(v));
}

}  // namespace

const char* toString(NeedleSource source) {
  switch (source) {
    case NeedleSource::Hough:
      return "hough";
    case NeedleSource::Ransac:
      return "ransac";
    case NeedleSource::Flow:
      return "flow";
    case NeedleSource::Kinematics:
      return "kinematics";
  }
  return "?";
}

NeedleSource needleSourceFromString(const std::string& name, const std::string& what) {
  for (int i = 0; i < kNeedleSourceCount; ++i) {
    const auto s = static_cast<NeedleSource>(i);
    if (name == toString(s)) return s;
  }
  throw Error(ErrorCode::InvalidArgument, what,
              "unknown detector '" + name + "' (expected hough, ransac, flow or kinematics)");
}

MeasurementCovariance tipAngleCovariance(const NeedleLine& line, const SourceNoise& noise) {
  // entry_x = tip_x - h cot θ, l = h / sin θ, h = tip_y - row.
  const double minSin = std::sin(5.0 * kDegree);
  double c = std::cos(line.angle), s = std::sin(line.angle);
  if (std::abs(s) < minSin) s = s < 0 ? -minSin : minSin;
  const double h = line.length * std::sin(line.angle);
  Eigen::Matrix<double, 4, 3> J = Eigen::Matrix<double, 4, 3>::Zero();
  J(0, 0) = 1.0;
  J(0, 1) = -c / s;
  J(0, 2) = h / (s * s);
  J(2, 2) = 1.0;
  J(3, 1) = 1.0 / s;
  J(3, 2) = -h * c / (s * s);
  const double tip2 = noise.tipSdPx * noise.tipSdPx, angle = noise.angleSdDeg * kDegree;
  const Eigen::Vector3d sigma2(tip2, tip2, angle * angle);
  MeasurementCovariance R = J * sigma2.asDiagonal() * J.transpose();
  R(1, 1) += 1e-2;
  return R;
}

FilterOptions trackerFilterOptions() {
  FilterOptions o;
  o.speedNoise = 400.0;
  o.gateChi2 = 9.49;  // chi2(4) at 95 %: a detector locked on a tissue line is a few sd off, not tens
  return o;
}

void NeedleTrackerOptions::validate() const {
  require(hough || ransac || flow || kinematics, ErrorCode::InvalidArgument, "detectors",
          "at least one of hough, ransac, flow, kinematics must be enabled");
  if (entryRow) requireFiniteNonNegative(*entryRow, "entryRow");
  requireFinitePositive(publishRate, "publishRate");
  requireFiniteNonNegative(detectionDelay, "detectionDelay");
  requireFiniteNonNegative(arrivalJitter, "arrivalJitter");
  requireFiniteNonNegative(maxHoldSeconds, "maxHoldSeconds");
  requireFiniteNonNegative(confidenceMargin, "confidenceMargin");
  require(reportLatency() < filter.historySeconds, ErrorCode::InvalidArgument, "detectionDelay",
          "detectionDelay + arrivalJitter must stay below the filter's history (" +
              std::to_string(filter.historySeconds) + " s)");
  for (const auto& [noise, name] :
       {std::pair{kinematicsNoise, "kinematicsNoise"}, std::pair{houghNoise, "houghNoise"},
        std::pair{ransacNoise, "ransacNoise"}, std::pair{flowNoise, "flowNoise"}}) {
    requireFinitePositive(noise.tipSdPx, name);
    requireFinitePositive(noise.angleSdDeg, name);
  }
  houghOptions.validate();
  ransacOptions.validate();
  if (flow) flowParams.validate();
  filter.validate();
  correction.validate();
}

NeedleTracker::NeedleTracker(const KinematicParams& calibration, std::vector<FeedbackSample> feedback,
                             const NeedleTrackerOptions& options, Backend* backend)
    : calibration_(calibration),
      feedback_(std::move(feedback)),
      options_(options),
      filter_(options_.filter),
      publisher_(options.publishRate),
      rng_(options.seed) {
  options_.validate();
  calibration_.validate();
  require(!feedback_.empty(), ErrorCode::InvalidArgument, "kinematics", "no feedback rows");
  for (std::size_t i = 0; i < feedback_.size(); ++i)
    require(
        std::isfinite(feedback_[i].tCapture) && (i == 0 || feedback_[i].tCapture > feedback_[i - 1].tCapture),
        ErrorCode::InvalidArgument, "kinematics",
        "capture times not finite and increasing at row " + std::to_string(i + 1));
  // A row with a non-finite length or angle is a fault of that row only:
  // skipped, and reported at the frame after it.
  const auto bad = [](const FeedbackSample& s) {
    return !std::isfinite(s.feedback.length_mm) || !std::isfinite(s.feedback.angle_deg);
  };
  for (const FeedbackSample& s : feedback_)
    if (bad(s)) badFeedbackTimes_.push_back(s.tCapture);
  std::erase_if(feedback_, bad);
  require(!feedback_.empty(), ErrorCode::InvalidArgument, "kinematics", "no feedback row with finite values");
  if (options_.flow) {
    require(backend != nullptr, ErrorCode::InvalidArgument, "flow", "the flow detector needs a backend");
    flow_ = std::make_unique<FlowNeedleDetector>(*backend, options_.flowParams);
  }
  if (options_.onlineCorrection && options_.hough && options_.flow)
    corrector_ = std::make_unique<KinematicsCorrector>(calibration_, options_.correction);
}

NeedleTracker::~NeedleTracker() = default;

const KinematicParams& NeedleTracker::params() const {
  return corrector_ ? corrector_->params() : calibration_;
}

ActuatorFeedback NeedleTracker::feedbackAt(double t) const {
  // Outside the stream the nearest row holds (the overlap of the stream with
  // the frames is checked up front).
  return *feedbackAtTime(feedback_, std::clamp(t, feedback_.front().tCapture, feedback_.back().tCapture));
}

bool NeedleTracker::feedbackCovers(double t) const {
  const auto after = std::lower_bound(feedback_.begin(), feedback_.end(), t,
                                      [](const FeedbackSample& s, double time) { return s.tCapture < time; });
  double nearest = std::numeric_limits<double>::infinity();
  if (after != feedback_.end()) nearest = after->tCapture - t;
  if (after != feedback_.begin()) nearest = std::min(nearest, t - std::prev(after)->tCapture);
  return nearest <= options_.maxHoldSeconds;
}

TrackedNeedleFrame NeedleTracker::skippedFrame(int frame, double t, const char* fault) {
  const auto tTotal = Clock::now();
  TrackedNeedleFrame out;
  out.frame = frame;
  out.t = t;
  out.params = params();
  out.faults.push_back(fault);
  out.ok = filter_.initialized() && t >= filter_.historyStart();
  if (out.ok) {
    out.fused = filter_.predict(t);
    out.fusedLine = out.fused.line();
  }
  lastFrame_ = frame;  // received, not dropped
  ++summary_.skippedFrames;
  ++summary_.faults[fault];
  out.ms["total"] = msSince(tTotal);
  return out;
}

void NeedleTracker::enqueue(double arrival, const Measurement& m) {
  const auto later = [](const Pending& a, const Pending& b) {
    return a.arrival != b.arrival ? a.arrival > b.arrival : a.order > b.order;
  };
  pending_.push_back({arrival, made_++, m});
  std::push_heap(pending_.begin(), pending_.end(), later);
}

void NeedleTracker::deliverUntil(double t) {
  const auto later = [](const Pending& a, const Pending& b) {
    return a.arrival != b.arrival ? a.arrival > b.arrival : a.order > b.order;
  };
  while (!pending_.empty() && pending_.front().arrival <= t) {
    std::pop_heap(pending_.begin(), pending_.end(), later);
    filter_.add(pending_.back().m);
    pending_.pop_back();
  }
}

TrackedNeedleFrame NeedleTracker::process(int frame, double t, const cv::Mat& grey) {
  const auto tTotal = Clock::now();
  requireDetectorFrames(grey, previous_, "track-needle");
  if (started_) {
    // Time faults: the frame cannot be put in order, so it is reported, not processed.
    if (!std::isfinite(t)) return skippedFrame(frame, lastT_, needle_fault::kTimeNotFinite);
    if (t == lastT_) return skippedFrame(frame, t, needle_fault::kTimeDuplicated);
    if (t < lastT_) return skippedFrame(frame, t, needle_fault::kTimeOutOfOrder);
  } else {
    require(std::isfinite(t), ErrorCode::InvalidArgument, "frame " + std::to_string(frame),
            "the first frame's capture time is not finite");
    const double k0 = feedback_.front().tCapture, k1 = feedback_.back().tCapture;
    require(feedbackCovers(t), ErrorCode::InvalidArgument, "kinematics",
            "the feedback (t_capture " + std::to_string(k0) + ".." + std::to_string(k1) +
                " s) does not overlap frame " + std::to_string(frame) + " at t = " + std::to_string(t) +
                " s");
    entryRow_ = options_.entryRow.value_or(0.12 * grey.rows);
  }

  TrackedNeedleFrame out;
  out.frame = frame;
  out.t = t;
  out.params = params();
  const auto fault = [&](const char* name) {
    out.faults.push_back(name);
    ++summary_.faults[name];
  };
  if (started_) {
    // Missing frames: a frame-number gap, or a time gap against the shortest interval so far.
    const int steps = std::max(1, frame - lastFrame_);
    int dropped = steps - 1;
    const double dt = t - lastT_;
    if (shortestInterval_ > 0 && dt >= 1.5 * shortestInterval_ * steps)
      dropped = std::max(dropped, static_cast<int>(std::lround(dt / shortestInterval_)) - 1);
    const double interval = dt / steps;
    shortestInterval_ = shortestInterval_ > 0 ? std::min(shortestInterval_, interval) : interval;
    if (dropped > 0) {
      out.droppedBefore = dropped;
      summary_.droppedFrames += dropped;
      fault(needle_fault::kFramesDropped);
      if (flow_) flow_->reset();
    }
  }
  for (; nextBadFeedback_ < badFeedbackTimes_.size() && badFeedbackTimes_[nextBadFeedback_] <= t;
       ++nextBadFeedback_)
    ++out.badFeedbackRows;
  if (out.badFeedbackRows > 0) {
    summary_.badFeedbackRows += out.badFeedbackRows;
    fault(needle_fault::kFeedbackNotFinite);
  }
  // The first frame overlaps the feedback (checked above): a later frame
  // without feedback near it means the stream stopped or has a gap.
  const bool stale = started_ && !feedbackCovers(t);
  if (stale) fault(needle_fault::kFeedbackStale);
  std::uniform_real_distribution<double> jitter(0.0, options_.arrivalJitter);
  const auto jitterOf = [&] { return options_.arrivalJitter > 0 ? jitter(rng_) : 0.0; };

  // The kinematics at the frame, and every feedback row captured up to it as
  // a measurement with the parameters in use now (made here, not on
  // delivery, so that the arrival order cannot change them).
  const auto tKin = Clock::now();
  // Without feedback the detectors search around the fused estimate.
  const NeedleLine kinematic =
      stale ? filter_.predict(t).line() : kinematicLine(out.params, feedbackAt(t), entryRow_);
  if (!started_) {
    // A broad prior from the first frame's kinematics, so that the arrival
    // order does not pick which measurement initialises the filter.
    State x = State::Zero();
    x << kinematic.entry.x(), kinematic.entry.y(), kinematic.angle, kinematic.length, 0.0;
    StateCovariance P = StateCovariance::Zero();
    P.topLeftCorner<4, 4>() = tipAngleCovariance(kinematic, {30.0, 10.0});
    P(kEntryY, kEntryY) = 30.0 * 30.0;
    P(kSpeed, kSpeed) = options_.filter.initialSpeedVariance;
    const double t0 = t - 1e-3;
    filter_.initialize(t0, x, P);
    while (nextFeedback_ < feedback_.size() && feedback_[nextFeedback_].tCapture < t0) ++nextFeedback_;
  }
  // The kinematics' error is a calibration bias shared by all the rows, not
  // independent noise: the rows of one frame interval together count as one
  // measurement with kinematicsNoise, each row's R times their number.
  const std::size_t firstRow = nextFeedback_;
  std::size_t rows = 0;
  while (firstRow + rows < feedback_.size() && feedback_[firstRow + rows].tCapture <= t) ++rows;
  for (; nextFeedback_ < firstRow + rows; ++nextFeedback_) {
    if (!options_.kinematics) continue;
    const FeedbackSample& s = feedback_[nextFeedback_];
    const NeedleLine line = kinematicLine(out.params, s.feedback, entryRow_);
    enqueue(s.tArrival + jitterOf(),
            measurementFromLine(
                static_cast<int>(NeedleSource::Kinematics), s.tCapture, line,
                static_cast<double>(rows) * tipAngleCovariance(line, options_.kinematicsNoise), 1.0));
  }
  const double kinMs = msSince(tKin);
  if (options_.kinematics)
    out.sources[NeedleSource::Kinematics] = {
        stale ? noDetection("kinematics", "no feedback within " + std::to_string(options_.maxHoldSeconds) +
                                              " s of the frame")
              : kinematicDetection(kinematic),
        stale ? 0.0 : 1.0, kinMs};
  out.ms["kinematics"] = kinMs;

  // The image detectors, each against the kinematic estimate.
  const auto detect = [&](NeedleSource source, auto&& run) {
    const auto t0 = Clock::now();
    NeedleSourceRecord r;
    r.detection = run();
    r.ms = msSince(t0);
    if (r.detection.ok)
      r.confidence = detectionConfidence(r.detection.line(), kinematic, options_.confidenceMargin);
    out.ms[toString(source)] = r.ms;
    return r;
  };
  NeedleSourceRecord hough, ransac, flow;
  if (options_.hough || options_.ransac)
    hough = detect(NeedleSource::Hough,
                   [&] { return detectNeedleHough(grey, previous_, kinematic, options_.houghOptions); });
  if (options_.ransac) {
    ransac = detect(NeedleSource::Ransac, [&] {
      return detectNeedleWeightedRansac(grey, previous_, kinematic, previousShaft_, hough.detection,
                                        options_.ransacOptions);
    });
    previousShaft_ = ransac.detection.ok ? ransac.detection.shaft : std::vector<Eigen::Vector2d>{};
  }
  if (options_.flow) {
    flow = detect(NeedleSource::Flow, [&] {
      if (previous_.empty()) return noDetection(FlowNeedleDetector::kName, "no previous frame");
      return flow_->detect(greyImage(previous_), greyImage(grey), kinematic);
    });
  }
  const auto sendImageDetection = [&](NeedleSource source, const NeedleSourceRecord& r,
                                      const SourceNoise& noise) {
    out.sources[source] = r;
    if (!r.detection.ok) return;
    enqueue(t + options_.detectionDelay + jitterOf(),
            measurementFromLine(static_cast<int>(source), t, r.detection.line(),
                                tipAngleCovariance(r.detection.line(), noise), r.confidence));
  };
  if (options_.hough) sendImageDetection(NeedleSource::Hough, hough, options_.houghNoise);
  if (options_.ransac) {
    // RANSAC's fallback is the Hough line itself: sent twice it would count
    // one detection as two independent ones.
    if (ransac.detection.fellBack && options_.hough)
      out.sources[NeedleSource::Ransac] = ransac;
    else
      sendImageDetection(NeedleSource::Ransac, ransac, options_.ransacNoise);
  }
  if (options_.flow) sendImageDetection(NeedleSource::Flow, flow, options_.flowNoise);

  // Online correction while Hough and flow agree; the next frame uses it.
  const auto tCorr = Clock::now();
  if (corrector_ && !stale && hough.detection.ok && flow.detection.ok)
    corrector_->add({t, feedbackAt(t), hough.detection.line(), flow.detection.line()});
  out.ms["correction"] = msSince(tCorr);

  // Everything captured by t has arrived once reportLatency has passed.
  const auto tFilter = Clock::now();
  deliverUntil(t + options_.reportLatency());
  out.published = publisher_.publishUntil(filter_, t);
  out.ok = filter_.initialized() && t >= filter_.historyStart();
  if (out.ok) {
    out.fused = filter_.predict(t);
    out.fusedLine = out.fused.line();
  }
  out.ms["filter"] = msSince(tFilter);

  ++summary_.frames;
  for (const auto& [source, r] : out.sources)
    if (r.detection.ok) ++summary_.okFrames[source];
  previous_ = grey.clone();
  started_ = true;
  lastT_ = t;
  lastFrame_ = frame;
  out.ms["total"] = msSince(tTotal);
  return out;
}

NeedleTrackerSummary NeedleTracker::summary() const {
  NeedleTrackerSummary s = summary_;
  const FilterCounters c = filter_.counters();
  s.tooOld = c.tooOld;
  s.rewinds = c.rewinds;
  s.applied = c.applied;
  for (int i = 0; i < kNeedleSourceCount; ++i) {
    const auto source = static_cast<NeedleSource>(i);
    s.rejected[source] = filter_.rejected(i);
    if (!s.okFrames.count(source)) s.okFrames[source] = 0;
  }
  s.corrections = corrector_ ? corrector_->history().size() : 0;
  return s;
}

}  // namespace strand::tracking::needle
