// The insertion mechanism's forward and inverse kinematics (Chen §4.1.1,
// Eqs. 4.1–4.2): actuator feedback (length l in mm, angle θ in degrees) to
// the needle tip in image pixels,
//   x = (p_l l + l_off) cos(p_θ θ + θ_off) x_scale − x_off
//   y = (p_l l + l_off) sin(p_θ θ + θ_off) y_scale − y_off
// so (−x_off, −y_off) is the centre of rotation in the image.
#pragma once

#include <Eigen/Core>
#include <array>

#include "strand/tracking/needle/needle_line.hpp"

namespace strand::tracking::needle {

// The eight parameters, in the units of the calibration file.
struct KinematicParams {
  double p_l = 1.0;        // pixels per mm of actuator travel
  double l_off = 0.0;      // pixels
  double p_theta = 1.0;    // unitless (degrees of needle angle per degree of feedback)
  double theta_off = 0.0;  // degrees
  double x_scale = 1.0;    // unitless
  double y_scale = 1.0;    // unitless
  double x_off = 0.0;      // pixels
  double y_off = 0.0;      // pixels

  static constexpr int kCount = 8;
  // The field names of the calibration file, in the order of toVector().
  static const std::array<const char*, kCount>& names();
  Eigen::Matrix<double, kCount, 1> toVector() const;
  static KinematicParams fromVector(const Eigen::Matrix<double, kCount, 1>& v);

  // InvalidArgument naming the field: non-finite values, zero p_l, p_theta
  // or scales.
  void validate() const;
  Eigen::Vector2d rotationCentre() const { return {-x_off, -y_off}; }
};

struct ActuatorFeedback {
  double length_mm = 0.0;
  double angle_deg = 0.0;
};

// Eqs. 4.1–4.2.
Eigen::Vector2d forwardKinematics(const KinematicParams& p, const ActuatorFeedback& f);

// The inverse of Eqs. 4.1–4.2, for tips with p_l l + l_off > 0 (the needle
// points away from the centre of rotation). InvalidArgument at the centre.
ActuatorFeedback inverseKinematics(const KinematicParams& p, const Eigen::Vector2d& tip);

// The needle's angle in the image (radians), the direction from the centre of
// rotation to the tip: with x_scale != y_scale it differs from p_θ θ + θ_off.
double kinematicImageAngle(const KinematicParams& p, const ActuatorFeedback& f);

// The kinematic estimate of the needle line: the tip of Eqs. 4.1–4.2, the
// image angle, and the entry where the axis crosses the row y = entryRow.
NeedleLine kinematicLine(const KinematicParams& p, const ActuatorFeedback& f, double entryRow);

}  // namespace strand::tracking::needle
