#include <cmath>
#include <numbers>
#include <string>

#include "strand/error.hpp"
#include "strand/tracking/needle/kinematics.hpp"

namespace strand::tracking::needle {
namespace {

constexpr double kDegToRad = std::numbers::pi / 180.0;

}  // namespace

const std::array<const char*, KinematicParams::kCount>& KinematicParams::names() {
  static const std::array<const char*, kCount> n = {"p_l",     "l_off",   "p_theta", "theta_off",
                                                    "x_scale", "y_scale", "x_off",   "y_off"};
  return n;
}

Eigen::Matrix<double, KinematicParams::kCount, 1> KinematicParams::toVector() const {
  Eigen::Matrix<double, kCount, 1> v;
  v << p_l, l_off, p_theta, theta_off, x_scale, y_scale, x_off, y_off;
  return v;
}

KinematicParams KinematicParams::fromVector(const Eigen::Matrix<double, kCount, 1>& v) {
  return {v[0], v[1], v[2], v[3], v[4], v[5], v[6], v[7]};
}

void KinematicParams::validate() const {
  const auto v = toVector();
  for (int i = 0; i < kCount; ++i)
    require(std::isfinite(v[i]), ErrorCode::InvalidArgument, std::string("kinematics.") + names()[i],
            "not a finite number");
  for (int i : {0, 2, 4, 5})
    require(v[i] != 0.0, ErrorCode::InvalidArgument, std::string("kinematics.") + names()[i],
            "must not be zero");
}

Eigen::Vector2d forwardKinematics(const KinematicParams& p, const ActuatorFeedback& f) {
  const double r = p.p_l * f.length_mm + p.l_off;
  const double a = (p.p_theta * f.angle_deg + p.theta_off) * kDegToRad;
  return {r * std::cos(a) * p.x_scale - p.x_off, r * std::sin(a) * p.y_scale - p.y_off};
}

ActuatorFeedback inverseKinematics(const KinematicParams& p, const Eigen::Vector2d& tip) {
  const double u = (tip.x() + p.x_off) / p.x_scale;
  const double w = (tip.y() + p.y_off) / p.y_scale;
  const double r = std::hypot(u, w);
  require(r > 0.0, ErrorCode::InvalidArgument, "inverse kinematics", "the tip is at the centre of rotation");
  const double a = std::atan2(w, u) / kDegToRad;
  return {(r - p.l_off) / p.p_l, (a - p.theta_off) / p.p_theta};
}

double kinematicImageAngle(const KinematicParams& p, const ActuatorFeedback& f) {
  const Eigen::Vector2d d = forwardKinematics(p, f) - p.rotationCentre();
  return std::atan2(d.y(), d.x());
}

NeedleLine kinematicLine(const KinematicParams& p, const ActuatorFeedback& f, double entryRow) {
  return lineFromTip(forwardKinematics(p, f), kinematicImageAngle(p, f), entryRow);
}

}  // namespace strand::tracking::needle
