#include <cmath>
#include <numbers>
#include <string>

#include "needle_least_squares.hpp"
#include "strand/error.hpp"
#include "strand/tracking/needle/kinematics_correction.hpp"

namespace strand::tracking::needle {
namespace {

constexpr double kRadToDeg = 180.0 / std::numbers::pi;
// The four parameters Eq. 4.6 refits: l_off, theta_off, x_off, y_off.
constexpr int kCorrected[4] = {1, 3, 6, 7};

}  // namespace

void CorrectionOptions::validate() const {
  auto positive = [](double v, const char* name) {
    require(std::isfinite(v) && v > 0, ErrorCode::InvalidArgument, std::string("correction.") + name,
            "must be > 0");
  };
  positive(maxTipDifference, "maxTipDifference");
  positive(maxAngleDifference, "maxAngleDifference");
  positive(angleWeight, "angleWeight");
  require(std::isfinite(penaltyWeight) && penaltyWeight >= 0, ErrorCode::InvalidArgument,
          "correction.penaltyWeight", "must be >= 0");
  require(window >= 1, ErrorCode::InvalidArgument, "correction.window", "must be >= 1");
  require(minSamples >= 1 && minSamples <= window, ErrorCode::InvalidArgument, "correction.minSamples",
          "must be in [1, window]");
  require(iterations >= 1, ErrorCode::InvalidArgument, "correction.iterations", "must be >= 1");
}

bool detectionsAgree(const DetectionPair& pair, const CorrectionOptions& options) {
  const double tipDiff = (pair.primary.tip() - pair.secondary.tip()).norm();
  const double angleDiff = std::abs(wrapAngle(pair.primary.angle - pair.secondary.angle)) * kRadToDeg;
  return tipDiff <= options.maxTipDifference && angleDiff <= options.maxAngleDifference;
}

KinematicParams correctKinematics(const KinematicParams& calibrated, const KinematicParams& start,
                                  const std::vector<CorrectionSample>& window,
                                  const CorrectionOptions& options) {
  options.validate();
  require(!window.empty(), ErrorCode::InvalidArgument, "kinematics correction", "empty window");
  const auto base = calibrated.toVector();
  auto expand = [&](const Eigen::VectorXd& x) {
    auto full = base;
    for (int k = 0; k < 4; ++k) full[kCorrected[k]] = x[k];
    return KinematicParams::fromVector(full);
  };
  Eigen::VectorXd x(4);
  const auto s = start.toVector();
  for (int k = 0; k < 4; ++k) x[k] = s[kCorrected[k]];
  const double penalty = std::sqrt(options.penaltyWeight);
  const auto n = static_cast<Eigen::Index>(window.size());
  auto residuals = [&](const Eigen::VectorXd& v) {
    const KinematicParams p = expand(v);
    Eigen::VectorXd r(3 * n + 4);
    for (Eigen::Index i = 0; i < n; ++i) {
      const CorrectionSample& w = window[static_cast<std::size_t>(i)];
      r.segment<2>(3 * i) = forwardKinematics(p, w.feedback) - w.tip;
      r[3 * i + 2] =
          options.angleWeight * wrapAngle(kinematicImageAngle(p, w.feedback) - w.angle) * kRadToDeg;
    }
    for (int k = 0; k < 4; ++k) r[3 * n + k] = penalty * (v[k] - base[kCorrected[k]]);
    return r;
  };
  return expand(detail::levenbergMarquardt(residuals, x, options.iterations));
}

KinematicsCorrector::KinematicsCorrector(KinematicParams calibrated, CorrectionOptions options)
    : calibrated_(calibrated), current_(calibrated), options_(options) {
  calibrated_.validate();
  options_.validate();
}

bool KinematicsCorrector::add(const DetectionPair& pair) {
  if (!detectionsAgree(pair, options_)) {
    ++rejected_;
    return false;
  }
  window_.push_back({pair.feedback, pair.primary.tip(), pair.primary.angle});
  while (window_.size() > options_.window) window_.pop_front();
  if (window_.size() >= options_.minSamples) {
    const std::vector<CorrectionSample> samples(window_.begin(), window_.end());
    current_ = correctKinematics(calibrated_, current_, samples, options_);
    history_.push_back({pair.t, current_, samples.size()});
  }
  return true;
}

}  // namespace strand::tracking::needle
