#include "strand/tracking/thread_velocity.hpp"

#include <Eigen/QR>
#include <cmath>
#include <vector>

#include "strand/error.hpp"

namespace strand::tracking {

void ThreadVelocityOptions::validate() const {
  require(std::isfinite(gain) && gain > 0 && gain <= 1, ErrorCode::InvalidArgument, "velocity gain",
          "must be in (0, 1]");
  require(std::isfinite(maxSpeedMmPerFrame) && maxSpeedMmPerFrame > 0, ErrorCode::InvalidArgument,
          "velocity maxSpeedMmPerFrame", "must be > 0");
}

ThreadVelocityModel::ThreadVelocityModel(ThreadVelocityOptions options) : options_(options) {
  options_.validate();
}

void ThreadVelocityModel::reset() {
  last_.reset();
  velocity_.reset();
}

Eigen::Matrix3Xd reexpressOnKnots(const Eigen::Matrix3Xd& values, const Eigen::VectorXd& fromKnots,
                                  const ThreadCurve& to) {
  if (values.cols() == to.controlCount() && fromKnots.size() == to.knots().size() &&
      (fromKnots - to.knots()).cwiseAbs().maxCoeff() < 1e-12)
    return values;
  // Basis functions are linear in the control points, so the values are a
  // curve of their own on the old knots; sample it and fit the new basis.
  const ThreadCurve field(values, fromKnots);
  const int samples = 4 * std::max(to.controlCount(), static_cast<int>(values.cols()));
  std::vector<double> u(static_cast<std::size_t>(samples));
  for (int i = 0; i < samples; ++i) u[static_cast<std::size_t>(i)] = static_cast<double>(i) / (samples - 1);
  const Eigen::MatrixXd A = to.basisMatrix(u);
  const Eigen::MatrixXd target = field.points(u).transpose();
  return A.colPivHouseholderQr().solve(target).transpose();
}

void ThreadVelocityModel::update(const ThreadCurve& measured, int frames) {
  require(frames >= 1, ErrorCode::InvalidArgument, "velocity update", "frames must be >= 1");
  if (last_) {
    const Eigen::Matrix3Xd previous = reexpressOnKnots(last_->controlPoints(), last_->knots(), measured);
    const Eigen::Matrix3Xd observed = (measured.controlPoints() - previous) / static_cast<double>(frames);
    Eigen::Matrix3Xd v = observed;
    if (velocity_) {
      const Eigen::Matrix3Xd old = reexpressOnKnots(*velocity_, last_->knots(), measured);
      v = (1.0 - options_.gain) * old + options_.gain * observed;
    } else {
      v = options_.gain * observed;
    }
    for (Eigen::Index i = 0; i < v.cols(); ++i) {
      const double speed = v.col(i).norm();
      if (speed > options_.maxSpeedMmPerFrame) v.col(i) *= options_.maxSpeedMmPerFrame / speed;
    }
    velocity_ = v;
  }
  last_ = measured;
}

ThreadCurve ThreadVelocityModel::predict(int frames) const {
  require(last_.has_value(), ErrorCode::InvalidArgument, "velocity predict", "no curve measured yet");
  if (!velocity_) return *last_;
  return ThreadCurve(last_->controlPoints() + *velocity_ * static_cast<double>(frames), last_->knots());
}

Eigen::Matrix3Xd ThreadVelocityModel::velocity() const {
  if (!last_) return {};
  if (!velocity_) return Eigen::Matrix3Xd::Zero(3, last_->controlCount());
  return *velocity_;
}

}  // namespace strand::tracking
