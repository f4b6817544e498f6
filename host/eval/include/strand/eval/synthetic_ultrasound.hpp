// In-plane needle insertions into layered, speckled tissue in 2-D
// ultrasound (Chen, chapters 3-4, as synthetic data), with the kinematics
// stream of the insertion mechanism. The true kinematic parameters
// (Eqs. 4.1-4.2) place the needle in every frame; the nominal calibration
// handed to a tracker is deliberately off by a documented amount.
//
// The mechanism is mounted on the probe, so probe motion (drift and
// breathing) moves the tissue in the image but not the needle: the truth tip
// is exactly the forward map of the true parameters at the frame time.
// Everything is deterministic from the seed.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "strand/io/json.hpp"
#include "strand/tracking/needle/kinematics.hpp"
#include "strand/tracking/needle/kinematics_io.hpp"

namespace strand::eval {

struct NeedleSceneOptions {
  int width = 480, height = 480;
  double fps = 30.0;                // frames; the kinematics run at kinematicsRate on the same clock
  std::uint32_t seed = 1;           // tissue, speckle, noise, the shaft's dropout
  double kinematicsRate = 100.0;    // Hz
  double kinematicsDelay = 0.004;   // s, arrival after capture, plus up to kinematicsJitter
  double kinematicsJitter = 0.003;  // s, uniform
  double lengthNoiseMm = 0.05;      // Gaussian, on the reported length
  double angleNoiseDeg = 0.05;      // Gaussian, on the reported angle
  // The nominal calibration's error (nominal - true), at 480 px; offsets
  // scale with the image like the parameters do.
  double nominalXOffError = 12.0;     // px
  double nominalYOffError = -8.0;     // px
  double nominalThetaOffError = 1.5;  // degrees
  double curvature = 4e-4;            // 1/px at 480 px: the shaft bends by κL²/8 at its middle
  double noiseSigma = 3.0;            // grey levels, additive per frame
  // InvalidArgument naming the option that is out of range (sizes 64..4096,
  // the height between half and twice the width).
  void validate() const;
};

// The truth of one frame.
struct NeedleFrameTruth {
  int frame = 0;
  double t = 0.0;                                   // s
  Eigen::Vector2d tip = Eigen::Vector2d::Zero();    // forward map of the true parameters, px
  Eigen::Vector2d entry = Eigen::Vector2d::Zero();  // the axis at the entry row, px
  double angleDeg = 0.0;                            // image angle of the axis (kinematicImageAngle)
  double lengthPx = 0.0;                            // entry to tip along the axis, signed
  double visibleFraction = 0.0;                 // of the inserted shaft: inside the image and not dropped out
  bool tipVisible = false;                      // inside the image and below the entry row
  bool paused = false;                          // zero insertion speed
  tracking::needle::ActuatorFeedback feedback;  // true (noise-free) actuator values
  Eigen::Vector2d probeOffset = Eigen::Vector2d::Zero();  // tissue motion in the image, px
  io::Json toJson() const;
};

class NeedleScene {
 public:
  explicit NeedleScene(const NeedleSceneOptions& options);

  const NeedleSceneOptions& options() const { return options_; }
  const tracking::needle::KinematicParams& trueParams() const { return true_; }
  const tracking::needle::KinematicParams& nominalParams() const { return nominal_; }
  double entryRow() const { return entryRow_; }  // the skin line, px

  // The true actuator values at time t (s): insertion with pauses, a slow
  // angle sway.
  tracking::needle::ActuatorFeedback feedbackAt(double t) const;
  bool pausedAt(double t) const;
  double insertionSpeedMm(double t) const;  // mm/s, 0 in pauses and at the end of travel
  Eigen::Vector2d probeOffset(double t) const;

  NeedleFrameTruth truth(int frame) const;
  cv::Mat render(int frame) const;  // CV_8UC1, width x height

  // The 100 Hz stream from t = 0 through `duration` seconds, with noise and
  // arrival delay (what writeFeedbackCsv writes).
  std::vector<tracking::needle::FeedbackSample> feedbackStream(double duration) const;

 private:
  double radiusAt(double t) const;  // p_l l + l_off, px
  NeedleSceneOptions options_;
  tracking::needle::KinematicParams true_, nominal_;
  double entryRow_ = 0, scale_ = 1;
  double startRadius_ = 0, maxRadius_ = 0, speedPx_ = 0;
  double dropoutStart_ = 0, dropoutLength_ = 0;  // px from the entry
  double angleFeedback0_ = 30.0;
  cv::Mat tissue_;  // CV_32F echogenicity x speckle, with a margin
  int margin_ = 0;
};

}  // namespace strand::eval
