// Dense disparity -> 3-D reprojection with the 4x4 matrix Q of
// cv::stereoRectify (cv::reprojectImageTo3D). One host-side description for
// the cpu, vulkan and opencl implementations (engine/cpu/reproject.cpp,
// engine/gpu/reproject.cpp, shaders/reproject.comp, kernels/reproject.cl,
// engine/stages/reproject_stage.cpp).
//
// For pixel (x, y) with disparity d: [X Y Z W]^T = Q [x y d 1]^T and the
// point is (X/W, Y/W, Z/W) in the rectified left camera frame, in the units
// of the calibration. A pixel is valid when d is finite, d >= minDisparity,
// W != 0 and the result is finite; invalid pixels write (0, 0, 0) and
// valid 0 (cv::reprojectImageTo3D writes Z = 10000 with
// handleMissingValues, inf where W = 0).
#pragma once

#include <array>
#include <memory>

#include "strand/stage.hpp"

namespace strand {

struct ReprojectParams {
  std::array<double, 16> q{};  // Q, row-major
  // Disparities below this are missing (StereoBM/SGBM mark them with
  // minDisparity - 1, after dividing the fixed-point output by 16).
  float minDisparity = 0.0f;

  // Throws InvalidArgument when Q is non-finite, singular, or its last row
  // does not depend on the disparity (no depth information).
  void validate(int width = 0, int height = 0) const;
};

// in: "disparity" (1 ch, pixels); out: "xyz" (3 ch) and "xyz_valid" (1 ch).
std::unique_ptr<Stage> makeReprojectStage(const ReprojectParams& params);

}  // namespace strand
