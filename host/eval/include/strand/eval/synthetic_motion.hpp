// Ground-truth flow fields for the motion tests and the accuracy figures in
// docs/motion-segmentation.md: tissue moving by a global affine motion, with
// a needle-shaped band inside it that moves along its own axis (the local
// tissue motion that the insertion drags along), plus noise and outliers.
#pragma once

#include <Eigen/Core>
#include <cstdint>

#include "strand/image.hpp"
#include "strand/motion/affine_motion.hpp"
#include "strand/motion/label_mask.hpp"

namespace strand::eval {

struct NeedleFlowScene {
  int width = 128;
  int height = 96;
  // The probe's motion, added everywhere.
  motion::AffineMotion tissue;
  // Insertion point (pixel coordinates), insertion angle (degrees from +x,
  // towards +y = down), band length and width (pixels).
  Eigen::Vector2d entry{14.0, 20.0};
  double angleDeg = 25.0;
  double length = 70.0;
  double bandWidth = 6.0;
  // Local motion of the band along the needle (pixels per frame).
  double speed = 1.5;
  // Gaussian blur (pixels) of the band's local motion: 0 = sharp edges; a
  // few pixels mimic the smooth flow boundaries of a variational flow.
  double edgeSoftness = 0.0;
  // Gaussian noise on each flow component (pixels).
  double noise = 0.0;
  // Fraction of pixels replaced by gross outliers: uniform in
  // [-outlierMagnitude, outlierMagnitude] per component.
  double outlierFraction = 0.0;
  double outlierMagnitude = 5.0;
  std::uint32_t seed = 1;
};

struct NeedleFlow {
  Image flow;                  // 2 channels
  motion::LabelMask truth;     // pixels whose centre lies in the band
  Eigen::Vector2d direction;   // unit insertion direction
  Eigen::Vector2d tip;         // entry + length * direction
  motion::LabelMask outliers;  // pixels replaced by outliers
};

NeedleFlow makeNeedleFlow(const NeedleFlowScene& scene);

}  // namespace strand::eval
