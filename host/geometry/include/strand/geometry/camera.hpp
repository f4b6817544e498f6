// Camera and stereo-rig models shared by the stereo geometry code.
// Conventions: right-handed camera frames, x right, y down, z forward;
// pixels (u, v) with (0, 0) at the centre of the top-left pixel; a point X
// in the world (or left-camera) frame maps to x_cam = R X + t. Distances are
// in the units of the calibration target (mm unless said otherwise).
#pragma once

#include <Eigen/Core>
#include <array>

namespace strand::geometry {

// OpenCV's pinhole model with distortion (k1, k2, p1, p2, k3).
struct Intrinsics {
  Eigen::Matrix3d K = Eigen::Matrix3d::Identity();
  std::array<double, 5> distortion{0, 0, 0, 0, 0};
  int width = 0;
  int height = 0;
};

// Rigid transform x_to = R x_from + t.
struct Pose {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
};

// Two calibrated cameras; `right` maps left-camera coordinates into the
// right camera (OpenCV stereoCalibrate's R, T). Rectification fields follow
// cv::stereoRectify (R1, R2, P1, P2, Q) and are zero until computed.
struct StereoRig {
  Intrinsics left;
  Intrinsics right;
  Pose rightFromLeft;
  Eigen::Matrix3d E = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d F = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d R1 = Eigen::Matrix3d::Identity(), R2 = Eigen::Matrix3d::Identity();
  Eigen::Matrix<double, 3, 4> P1 = Eigen::Matrix<double, 3, 4>::Zero();
  Eigen::Matrix<double, 3, 4> P2 = Eigen::Matrix<double, 3, 4>::Zero();
  Eigen::Matrix4d Q = Eigen::Matrix4d::Zero();
};

}  // namespace strand::geometry
