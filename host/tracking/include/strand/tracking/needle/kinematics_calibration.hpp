// Offline calibration of the eight kinematic parameters (Chen Eq. 4.3): a
// robust (IRLS, Cauchy or Huber) Levenberg–Marquardt fit of the forward map
// to detected tips over a sweep of the actuators.
//
// Gauge: scaling p_l and l_off by k and both scales by 1/k gives the same
// tips, so the eight parameters are fixed only up to that factor. The fit
// keeps x_scale at its initial value (1 by default: lengths in x pixels) and
// fits the other seven.
#pragma once

#include <Eigen/Core>
#include <array>
#include <vector>

#include "strand/tracking/needle/kinematics.hpp"

namespace strand::tracking::needle {

struct CalibrationSample {
  ActuatorFeedback feedback;
  Eigen::Vector2d tip = Eigen::Vector2d::Zero();  // the detected tip (x_h, y_h), pixels
};

enum class RobustLoss { LeastSquares, Huber, Cauchy };

struct CalibrationOptions {
  RobustLoss loss = RobustLoss::Cauchy;
  // Loss scale in robust sigmas (1.4826 · median |residual|, at least
  // minScale pixels), re-estimated at every reweighting.
  double lossScale = 2.385;    // Cauchy's 95 % efficiency constant
  double minScale = 0.25;      // pixels
  double outlierSigmas = 3.0;  // residuals above this many robust sigmas are reported as outliers
  int reweightings = 30;
  int iterations = 20;  // Levenberg–Marquardt steps per reweighting
  // Which parameters the fit moves, in the order of KinematicParams::names();
  // the others keep their initial values. By default all but x_scale (the
  // gauge). A short sweep of the actuators does not separate p_θ from θ_off
  // or the scales from p_l: hold those at their design values there.
  std::array<bool, KinematicParams::kCount> free{true, true, true, true, false, true, true, true};
  // InvalidArgument naming the field; also for no free parameter and for
  // p_l, l_off, x_scale and y_scale all free (the gauge is not fixed).
  void validate() const;
};

struct KinematicCalibration {
  KinematicParams params;
  std::vector<double> residuals;  // |tip − forward(feedback)| per sample, pixels
  std::vector<bool> inlier;       // residual <= outlierSigmas robust sigmas
  int inliers = 0;
  double rmsInlier = 0.0;       // RMS residual over the inliers, pixels
  double medianResidual = 0.0;  // pixels
  double robustSigma = 0.0;     // pixels
};

// Needs at least 8 samples and a start `initial` (e.g. the design values)
// that puts the tips on the right side of the centre of rotation.
KinematicCalibration calibrateKinematics(const std::vector<CalibrationSample>& samples,
                                         const KinematicParams& initial,
                                         const CalibrationOptions& options = {});

}  // namespace strand::tracking::needle
