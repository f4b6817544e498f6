// Online correction of the kinematics from the image detectors (Chen §4.1.4,
// Eq. 4.6): while the two image detectors agree on the tip and the angle
// (a maximum-difference test), the primary detector's tips and angles refit
// x_off, y_off, l_off and θ_off over a sliding window, with a penalty on the
// change from the calibrated values (the Δp of Eq. 4.6).
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <deque>
#include <vector>

#include "strand/tracking/needle/kinematics.hpp"
#include "strand/tracking/needle/needle_line.hpp"

namespace strand::tracking::needle {

// One frame's detections with the feedback at its capture time.
struct DetectionPair {
  double t = 0.0;  // capture time, seconds
  ActuatorFeedback feedback;
  NeedleLine primary;    // the more accurate detector (Hough in the thesis)
  NeedleLine secondary;  // the other one (tissue motion)
};

// A window entry: the primary detection of an agreeing pair.
struct CorrectionSample {
  ActuatorFeedback feedback;
  Eigen::Vector2d tip = Eigen::Vector2d::Zero();  // pixels
  double angle = 0.0;                             // radians, image angle
};

struct CorrectionOptions {
  double maxTipDifference = 10.0;   // pixels, between the two detectors' tips
  double maxAngleDifference = 8.0;  // degrees, between the two detectors' angles
  std::size_t window = 30;          // samples kept
  std::size_t minSamples = 5;       // samples before the first refit
  double angleWeight = 1.0;         // pixels per degree of angle residual in Eq. 4.6
  double penaltyWeight = 0.05;      // weight of each squared parameter change (px², deg²) in Δp
  int iterations = 20;              // Gauss–Newton / Levenberg–Marquardt steps
  void validate() const;
};

// The maximum-difference test of §4.1.4.
bool detectionsAgree(const DetectionPair& pair, const CorrectionOptions& options);

// Minimises Eq. 4.6 over x_off, y_off, l_off, θ_off (the other four stay at
// `calibrated`'s values), starting from `start`; the penalty pulls towards
// `calibrated`.
KinematicParams correctKinematics(const KinematicParams& calibrated, const KinematicParams& start,
                                  const std::vector<CorrectionSample>& window,
                                  const CorrectionOptions& options);

struct CorrectedParams {
  double t = 0.0;
  KinematicParams params;
  std::size_t samples = 0;  // window size used
};

// The trackers' loop hands every frame's detections to add(); the corrected
// parameters follow the agreeing detections.
class KinematicsCorrector {
 public:
  explicit KinematicsCorrector(KinematicParams calibrated, CorrectionOptions options = {});

  // True when the pair passed the agreement test (and entered the window).
  bool add(const DetectionPair& pair);

  const KinematicParams& params() const { return current_; }
  const KinematicParams& calibrated() const { return calibrated_; }
  // One entry per refit, in the order they happened.
  const std::vector<CorrectedParams>& history() const { return history_; }
  std::size_t rejected() const { return rejected_; }

 private:
  KinematicParams calibrated_;
  KinematicParams current_;
  CorrectionOptions options_;
  std::deque<CorrectionSample> window_;
  std::vector<CorrectedParams> history_;
  std::size_t rejected_ = 0;
};

}  // namespace strand::tracking::needle
