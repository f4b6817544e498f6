#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "needle_least_squares.hpp"
#include "strand/error.hpp"
#include "strand/tracking/needle/kinematics_calibration.hpp"

namespace strand::tracking::needle {
namespace {

using ParamVector = Eigen::Matrix<double, KinematicParams::kCount, 1>;

double median(std::vector<double> v) {
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

double lossWeight(RobustLoss loss, double r, double c) {
  switch (loss) {
    case RobustLoss::LeastSquares:
      return 1.0;
    case RobustLoss::Huber:
      return r <= c ? 1.0 : c / r;
    case RobustLoss::Cauchy:
      return 1.0 / (1.0 + (r / c) * (r / c));
  }
  return 1.0;
}

std::vector<double> residualNorms(const std::vector<CalibrationSample>& samples, const KinematicParams& p) {
  std::vector<double> out;
  out.reserve(samples.size());
  for (const auto& s : samples) out.push_back((forwardKinematics(p, s.feedback) - s.tip).norm());
  return out;
}

}  // namespace

void CalibrationOptions::validate() const {
  require(std::isfinite(lossScale) && lossScale > 0, ErrorCode::InvalidArgument, "calibration.lossScale",
          "must be > 0");
  require(std::isfinite(minScale) && minScale > 0, ErrorCode::InvalidArgument, "calibration.minScale",
          "must be > 0");
  require(std::isfinite(outlierSigmas) && outlierSigmas > 0, ErrorCode::InvalidArgument,
          "calibration.outlierSigmas", "must be > 0");
  require(reweightings >= 1, ErrorCode::InvalidArgument, "calibration.reweightings", "must be >= 1");
  require(iterations >= 1, ErrorCode::InvalidArgument, "calibration.iterations", "must be >= 1");
  require(std::find(free.begin(), free.end(), true) != free.end(), ErrorCode::InvalidArgument,
          "calibration.free", "no parameter to fit");
  require(!(free[0] && free[1] && free[4] && free[5]), ErrorCode::InvalidArgument, "calibration.free",
          "p_l, l_off, x_scale and y_scale cannot all be fitted (the gauge: hold one scale)");
}

KinematicCalibration calibrateKinematics(const std::vector<CalibrationSample>& samples,
                                         const KinematicParams& initial, const CalibrationOptions& options) {
  options.validate();
  initial.validate();
  require(samples.size() >= 8, ErrorCode::InvalidArgument, "kinematic calibration",
          "needs at least 8 samples, got " + std::to_string(samples.size()));
  for (std::size_t i = 0; i < samples.size(); ++i)
    require(samples[i].tip.allFinite() && std::isfinite(samples[i].feedback.length_mm) &&
                std::isfinite(samples[i].feedback.angle_deg),
            ErrorCode::InvalidArgument, "kinematic calibration",
            "sample " + std::to_string(i) + " is not finite");

  // The free parameters (options.free; by default all but x_scale).
  const ParamVector start = initial.toVector();
  auto expand = [&](const Eigen::VectorXd& free) {
    ParamVector full = start;
    for (int i = 0, k = 0; i < KinematicParams::kCount; ++i)
      if (options.free[static_cast<std::size_t>(i)]) full[i] = free[k++];
    return KinematicParams::fromVector(full);
  };
  Eigen::VectorXd free(std::count(options.free.begin(), options.free.end(), true));
  for (int i = 0, k = 0; i < KinematicParams::kCount; ++i)
    if (options.free[static_cast<std::size_t>(i)]) free[k++] = start[i];

  std::vector<double> weights(samples.size(), 1.0);
  double sigma = 0.0;
  for (int round = 0; round < options.reweightings; ++round) {
    const std::vector<double> r = residualNorms(samples, expand(free));
    sigma = std::max(options.minScale, 1.4826 * median(r));
    const double c = options.lossScale * sigma;
    for (std::size_t i = 0; i < samples.size(); ++i)
      weights[i] = std::sqrt(lossWeight(options.loss, r[i], c));
    auto residuals = [&](const Eigen::VectorXd& x) {
      const KinematicParams p = expand(x);
      Eigen::VectorXd out(2 * static_cast<Eigen::Index>(samples.size()));
      for (std::size_t i = 0; i < samples.size(); ++i)
        out.segment<2>(2 * static_cast<Eigen::Index>(i)) =
            weights[i] * (forwardKinematics(p, samples[i].feedback) - samples[i].tip);
      return out;
    };
    const Eigen::VectorXd next = detail::levenbergMarquardt(residuals, free, options.iterations);
    const double change = (next - free).norm();
    free = next;
    if (change <= 1e-10 * (1.0 + free.norm()) && round > 0) break;
  }

  KinematicCalibration out;
  out.params = expand(free);
  out.residuals = residualNorms(samples, out.params);
  out.medianResidual = median(out.residuals);
  out.robustSigma = std::max(options.minScale, 1.4826 * out.medianResidual);
  double sum = 0.0;
  out.inlier.resize(samples.size());
  for (std::size_t i = 0; i < samples.size(); ++i) {
    out.inlier[i] = out.residuals[i] <= options.outlierSigmas * out.robustSigma;
    if (out.inlier[i]) {
      ++out.inliers;
      sum += out.residuals[i] * out.residuals[i];
    }
  }
  out.rmsInlier = out.inliers > 0 ? std::sqrt(sum / out.inliers) : 0.0;
  return out;
}

}  // namespace strand::tracking::needle
