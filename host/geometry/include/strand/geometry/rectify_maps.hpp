// Undistortion and rectification maps for cv::remap and the engine's remap
// stage (strand/remap.hpp), built with cv::initUndistortRectifyMap. A map is
// a 2-channel float image: pixel (x, y) of the output holds the source
// coordinates (sx, sy) to sample, pixel centres at integers (CV_32FC2).
#pragma once

#include <Eigen/Core>
#include <utility>

#include "strand/geometry/camera.hpp"
#include "strand/image.hpp"

namespace strand::geometry {

// The map that undistorts `camera` and rotates it by R (rectified-from-
// camera, cv::stereoRectify's R1/R2) into a pinhole camera newK, for an
// output of width x height. Throws InvalidArgument on invalid intrinsics,
// a non-orthogonal R, a singular newK or a non-positive size.
Image undistortRectifyMap(const Intrinsics& camera, const Eigen::Matrix3d& R, const Eigen::Matrix3d& newK,
                          int width, int height);
// Undistortion only: R = I, newK = K, the camera's own size.
Image undistortMap(const Intrinsics& camera);

struct RectificationMaps {
  Image left, right;  // 2 ch each
};

// Both views of a rectified rig (R1, P1, R2, P2 set, e.g. by
// cv::stereoRectify). width, height: output size; 0 takes the left camera's
// size. Throws InvalidArgument when the rig is not rectified.
RectificationMaps rectificationMaps(const StereoRig& rig, int width = 0, int height = 0);

// Splits an interleaved map into map_x and map_y (RemapMapLayout::Separate).
std::pair<Image, Image> splitMap(const Image& map);

}  // namespace strand::geometry
