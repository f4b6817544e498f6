// A rig's cameras as OpenCV matrices, and its rectification by
// cv::stereoRectify, for rigs built in code (synthetic scenes, benchmarks,
// tests) rather than calibrated from images (stereo_calibration.hpp).
#pragma once

#include <opencv2/core.hpp>

#include "strand/geometry/camera.hpp"

namespace strand::geometry {

struct CvCamera {
  cv::Mat K;  // 3x3 CV_64F
  cv::Mat D;  // 1x5 CV_64F: k1 k2 p1 p2 k3
};
CvCamera toCv(const Intrinsics& camera);

// Sets rig.R1, R2, P1, P2 and Q from its intrinsics and rightFromLeft with
// cv::stereoRectify(CALIB_ZERO_DISPARITY, alpha) at the left camera's size.
void rectifyRig(StereoRig& rig, double alpha = 0);

}  // namespace strand::geometry
