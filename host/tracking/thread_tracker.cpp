#include "strand/tracking/thread_tracker.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <string>

#include "strand/error.hpp"
#include "strand/geometry/camera_model.hpp"

namespace strand::tracking {
namespace {

using Clock = std::chrono::steady_clock;

double msSince(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

std::string fixed(double v, int digits = 2) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

// V = |V'| (V' = v1 V with v1 a unit vector): the initialisation's
// 1-channel vesselness from the iteration's 2-channel field, on the host.
Image magnitude(const Image& field) {
  Image out(field.width(), field.height(), 1);
  const float* in = field.data();
  float* o = out.data();
  for (std::size_t i = 0; i < out.pixelCount(); ++i) o[i] = std::hypot(in[2 * i], in[2 * i + 1]);
  return out;
}

const char* viewName(int i) {
  return i == 0 ? "left" : "right";
}

}  // namespace

void ThreadLossRule::validate() const {
  require(std::isfinite(minRidgeFraction) && minRidgeFraction >= 0 && minRidgeFraction <= 1,
          ErrorCode::InvalidArgument, "loss minRidgeFraction", "must be in [0, 1]");
  require(std::isfinite(maxResidualPx) && maxResidualPx > 0, ErrorCode::InvalidArgument, "loss maxResidualPx",
          "must be > 0");
  require(std::isfinite(minEnergyRatio) && minEnergyRatio >= 0 && minEnergyRatio <= 1,
          ErrorCode::InvalidArgument, "loss minEnergyRatio", "must be in [0, 1]");
  require(std::isfinite(maxLengthJump) && maxLengthJump > 0, ErrorCode::InvalidArgument, "loss maxLengthJump",
          "must be > 0");
  require(std::isfinite(maxReinitialisedResidualRatio) && maxReinitialisedResidualRatio >= 1,
          ErrorCode::InvalidArgument, "loss maxReinitialisedResidualRatio", "must be >= 1");
}

ThreadTrackerOptions::ThreadTrackerOptions() {
  // The suture is darker than the tissue and 2-3 px wide at 640x480.
  frangi.polarity = Polarity::Dark;
  frangi.sigmas = {1.0f, 1.5f};
  frangi.cAuto = true;
}

void ThreadTrackerOptions::validate() const {
  frangi.validate();
  if (blur) blur->validate();
  initialisation.validate();
  iteration.validate();
  velocityModel.validate();
  loss.validate();
  require(std::isfinite(windowMarginPx) && windowMarginPx >= 0, ErrorCode::InvalidArgument, "windowMarginPx",
          "must be >= 0");
  require(windowStepPx >= 1 && windowStepPx <= 1024, ErrorCode::InvalidArgument, "windowStepPx",
          "must be 1..1024");
}

ThreadTracker::ThreadTracker(Backend& backend, geometry::StereoRig rig, ThreadTrackerOptions options)
    : segmenter_(backend, options.frangi, options.blur),
      rig_(std::move(rig)),
      options_(std::move(options)),
      velocity_(options_.velocityModel) {
  options_.validate();
  width_ = rig_.left.width;
  height_ = rig_.left.height;
  require(width_ > 0 && height_ > 0 && rig_.right.width == width_ && rig_.right.height == height_,
          ErrorCode::InvalidArgument, "rig",
          "the thread tracker needs two cameras with one image size, got " + std::to_string(rig_.left.width) +
              "x" + std::to_string(rig_.left.height) + " and " + std::to_string(rig_.right.width) + "x" +
              std::to_string(rig_.right.height));
}

ThreadCurve ThreadTracker::predicted(int frame) const {
  const int frames = std::max(1, frame - curveFrame_);
  return options_.velocity ? velocity_.predict(frames) : *curve_;
}

std::pair<PixelWindow, PixelWindow> ThreadTracker::windowsFor(const ThreadCurve& curve, int) const {
  const PixelWindow whole{0, 0, width_, height_};
  const geometry::View views[2] = {geometry::leftView(rig_), geometry::rightView(rig_)};
  const Eigen::Matrix3Xd points = curve.pointsEvery(1.0);
  float maxSigma = 0.0f;
  for (float s : options_.frangi.sigmas) maxSigma = std::max(maxSigma, s);
  // Frangi's Gaussian reaches 3 sigma; the blur its own radius.
  double margin = options_.windowMarginPx + 3.0 * maxSigma;
  if (options_.blur) margin += BlurParams::radiusFor(options_.blur->sigma);
  Eigen::Vector2d lo[2], hi[2];
  for (int v = 0; v < 2; ++v) {
    lo[v].setConstant(std::numeric_limits<double>::infinity());
    hi[v].setConstant(-std::numeric_limits<double>::infinity());
    for (Eigen::Index i = 0; i < points.cols(); ++i) {
      Eigen::Vector2d uv;
      if (!geometry::tryProjectPixel(views[v], points.col(i), &uv) || !uv.allFinite()) return {whole, whole};
      lo[v] = lo[v].cwiseMin(uv);
      hi[v] = hi[v].cwiseMax(uv);
    }
  }
  const auto roundUp = [&](double size, int limit) {
    const int step = options_.windowStepPx;
    return std::min(limit, static_cast<int>(std::ceil(size / step)) * step);
  };
  const int w = roundUp(std::max(hi[0].x() - lo[0].x(), hi[1].x() - lo[1].x()) + 2 * margin + 1, width_);
  const int h = roundUp(std::max(hi[0].y() - lo[0].y(), hi[1].y() - lo[1].y()) + 2 * margin + 1, height_);
  // A window nearly as large as the frame saves little and costs a pipeline.
  if (static_cast<double>(w) * h > 0.7 * static_cast<double>(width_) * height_) return {whole, whole};
  PixelWindow out[2];
  for (int v = 0; v < 2; ++v) {
    const Eigen::Vector2d centre = 0.5 * (lo[v] + hi[v]);
    const int x = static_cast<int>(std::lround(centre.x() - 0.5 * w));
    const int y = static_cast<int>(std::lround(centre.y() - 0.5 * h));
    out[v] = {std::clamp(x, 0, width_ - w), std::clamp(y, 0, height_ - h), w, h};
  }
  return {out[0], out[1]};
}

bool ThreadTracker::iterateAndCheck(ThreadTrackFrame& f, const ThreadCurve& start, const Image& left,
                                    const Image& right, const std::optional<double>& previousLength) {
  ThreadIterationOptions o = options_.iteration;
  // V_cl from where the thread was seen (thread_iteration.hpp says why).
  if (reference_) o.cutoff = 0.5 * (reference_->cutoff[0] + reference_->cutoff[1]);
  const auto start_time = Clock::now();
  std::optional<ThreadIterationResult> result;
  try {
    result = iterate(start, left, right, rig_, o);
  } catch (const Error& e) {
    // A curve that left the front of a camera: lost, not a failure.
    f.ms["iterate"] += msSince(start_time);
    f.reason = std::string("iteration: ") + e.what();
    return false;
  }
  f.ms["iterate"] += msSince(start_time);
  const ThreadIterationResult& r = *result;
  f.curve = r.curve;
  f.iterations += r.iterations;
  f.views = r.views;
  const ThreadLossRule& rule = options_.loss;
  for (int v = 0; v < 2; ++v) {
    const ViewResidual& res = r.views[static_cast<std::size_t>(v)];
    if (res.ridgeFraction < rule.minRidgeFraction) {
      f.reason = std::string(viewName(v)) + " ridge fraction " + fixed(res.ridgeFraction) + " < " +
                 fixed(rule.minRidgeFraction);
      return false;
    }
    if (res.rmsPx > rule.maxResidualPx) {
      f.reason = std::string(viewName(v)) + " residual " + fixed(res.rmsPx) + " px > " +
                 fixed(rule.maxResidualPx) + " px";
      return false;
    }
    if (reference_ && res.energy > rule.minEnergyRatio * reference_->energy[static_cast<std::size_t>(v)]) {
      f.reason = std::string(viewName(v)) + " energy " + fixed(res.energy, 3) + " above " +
                 fixed(rule.minEnergyRatio) + " x the reference " +
                 fixed(reference_->energy[static_cast<std::size_t>(v)], 3);
      return false;
    }
  }
  if (previousLength && *previousLength > 0) {
    const double jump = std::abs(r.curve.length() / *previousLength - 1.0);
    if (jump > rule.maxLengthJump) {
      f.reason = "length jump " + fixed(100 * jump, 1) + " % (" + fixed(*previousLength, 1) + " -> " +
                 fixed(r.curve.length(), 1) + " mm)";
      return false;
    }
  }
  f.reason.clear();
  return true;
}

bool ThreadTracker::initialise(ThreadTrackFrame& f, const Image& left, const Image& right) {
  const auto start = Clock::now();
  const std::optional<Eigen::Vector2i> seed = firstInitialisation_ ? options_.seed : std::nullopt;
  const bool userSeed = firstInitialisation_ && options_.seed.has_value();
  firstInitialisation_ = false;
  ThreadInitialisation init;
  try {
    init = initialiseThread(rig_, magnitude(left), magnitude(right), seed, options_.initialisation);
  } catch (const Error& e) {
    f.ms["initialise"] += msSince(start);
    // The user's seed is input: a seed outside the image or on no ridge is
    // the caller's error. An automatic one that finds nothing is a lost frame.
    if (userSeed) throw;
    f.reason = std::string("initialisation: ") + e.what();
    return false;
  }
  f.ms["initialise"] += msSince(start);
  if (init.curves.empty()) {
    f.reason = "initialisation: no curve";
    return false;
  }
  f.initialised = true;
  // The reference (V_cl, energy) comes from this frame: the automatic V_cl
  // of the iteration on the freshly initialised curve.
  const std::optional<Reference> old = reference_;
  reference_.reset();
  if (!iterateAndCheck(f, init.curves.front(), left, right, std::nullopt)) {
    reference_ = old;
    return false;
  }
  for (std::size_t v = 0; old && v < 2; ++v) {
    const double limit = options_.loss.maxReinitialisedResidualRatio * old->residualPx[v];
    if (f.views[v].rmsPx > limit) {
      f.reason = std::string("re-initialisation: ") + viewName(static_cast<int>(v)) + " residual " +
                 fixed(f.views[v].rmsPx) + " px > " + fixed(options_.loss.maxReinitialisedResidualRatio, 1) +
                 " x the thread's " + fixed(old->residualPx[v]) + " px";
      reference_ = old;
      return false;
    }
  }
  Reference ref;
  for (std::size_t v = 0; v < 2; ++v) {
    ref.cutoff[v] = f.views[v].cutoff;
    ref.energy[v] = f.views[v].energy;
    ref.residualPx[v] = f.views[v].rmsPx;
  }
  reference_ = ref;
  return true;
}

void ThreadTracker::accept(const ThreadTrackFrame& f) {
  const int frames = curve_ ? std::max(1, f.frame - curveFrame_) : 1;
  if (f.initialised || !curve_) velocity_.reset();
  velocity_.update(*f.curve, frames);
  curve_ = f.curve;
  curveFrame_ = f.frame;
}

void ThreadTracker::lose() {
  curve_.reset();
  velocity_.reset();
}

namespace {

void requireFrameSize(const Image& image, int width, int height, const char* what) {
  require(image.width() == width && image.height() == height, ErrorCode::InvalidImage, what,
          "is " + std::to_string(image.width()) + "x" + std::to_string(image.height()) +
              ", but the rig's images are " + std::to_string(width) + "x" + std::to_string(height));
}

}  // namespace

bool ThreadTracker::reinitialise(ThreadTrackFrame& f, const Image& left, const Image& right) {
  const std::string lostReason = f.reason;
  const bool ok = initialise(f, left, right);
  if (!ok && !lostReason.empty()) f.reason = lostReason + "; re-" + f.reason;
  return ok;
}

void ThreadTracker::conclude(ThreadTrackFrame& f, bool ok) {
  if (ok) {
    accept(f);
  } else {
    lose();
  }
  f.ok = ok;
}

ThreadTrackFrame ThreadTracker::process(int frame, const Image& leftGrey, const Image& rightGrey) {
  const auto start = Clock::now();
  requireFrameSize(leftGrey, width_, height_, "left image");
  requireFrameSize(rightGrey, width_, height_, "right image");
  ThreadTrackFrame f;
  f.frame = frame;
  std::optional<ThreadCurve> prediction;
  const auto predictStart = Clock::now();
  if (curve_) prediction = predicted(frame);
  f.ms["predict"] = msSince(predictStart);
  StereoFields fields;
  if (prediction && !options_.fullFrame) {
    const auto [lw, rw] = windowsFor(*prediction, frame);
    fields = segmenter_.segment(leftGrey, rightGrey, lw, rw);
  } else {
    fields = segmenter_.segment(leftGrey, rightGrey);
  }
  f.ms["segment"] = fields.ms;
  f.leftWindow = fields.leftWindow;
  f.rightWindow = fields.rightWindow;
  f.fullFrame = fields.leftWindow == PixelWindow{0, 0, width_, height_};
  bool ok = prediction && iterateAndCheck(f, *prediction, fields.left, fields.right, curve_->length());
  if (!ok) {
    if (!f.fullFrame) {
      fields = segmenter_.segment(leftGrey, rightGrey);
      f.ms["segment"] += fields.ms;
      f.fullFrame = true;
      f.leftWindow = fields.leftWindow;
      f.rightWindow = fields.rightWindow;
    }
    ok = reinitialise(f, fields.left, fields.right);
  }
  conclude(f, ok);
  f.ms["total"] = msSince(start);
  return f;
}

ThreadTrackFrame ThreadTracker::track(int frame, const Image& leftField, const Image& rightField) {
  const auto start = Clock::now();
  requireFrameSize(leftField, width_, height_, "left field");
  requireFrameSize(rightField, width_, height_, "right field");
  ThreadTrackFrame f;
  f.frame = frame;
  f.leftWindow = f.rightWindow = {0, 0, width_, height_};
  std::optional<ThreadCurve> prediction;
  const auto predictStart = Clock::now();
  if (curve_) prediction = predicted(frame);
  f.ms["predict"] = msSince(predictStart);
  bool ok = prediction && iterateAndCheck(f, *prediction, leftField, rightField, curve_->length());
  if (!ok) ok = reinitialise(f, leftField, rightField);
  conclude(f, ok);
  f.ms["total"] = msSince(start);
  return f;
}

}  // namespace strand::tracking
