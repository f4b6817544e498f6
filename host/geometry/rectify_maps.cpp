#include "strand/geometry/rectify_maps.hpp"

#include <Eigen/LU>
#include <cstring>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <string>

#include "strand/error.hpp"
#include "strand/geometry/camera_model.hpp"

namespace strand::geometry {

Image undistortRectifyMap(const Intrinsics& camera, const Eigen::Matrix3d& R, const Eigen::Matrix3d& newK,
                          int width, int height) {
  const std::string ctx = "rectification map";
  validateIntrinsics(camera, ctx + " (camera)");
  require(width > 0 && height > 0, ErrorCode::InvalidArgument, ctx,
          "output size must be positive, got " + std::to_string(width) + "x" + std::to_string(height));
  validatePose(Pose{R, Eigen::Vector3d::Zero()}, false, ctx + " (R)");
  require(newK.allFinite() && newK(0, 0) > 0 && newK(1, 1) > 0 && std::abs(newK(2, 2) - 1) < 1e-12 &&
              newK(1, 0) == 0 && newK(2, 0) == 0 && newK(2, 1) == 0,
          ErrorCode::InvalidArgument, ctx,
          "new camera matrix must be finite, upper triangular, with fx, fy > 0 and K(2,2) = 1");
  cv::Mat K, D(1, 5, CV_64F), Rm, P;
  cv::eigen2cv(camera.K, K);
  for (int i = 0; i < 5; ++i) D.at<double>(0, i) = camera.distortion[i];
  cv::eigen2cv(R, Rm);
  cv::eigen2cv(newK, P);
  cv::Mat map, unused;
  cv::initUndistortRectifyMap(K, D, Rm, P, cv::Size(width, height), CV_32FC2, map, unused);
  Image out(width, height, 2);
  for (int y = 0; y < height; ++y) std::memcpy(out.row(y), map.ptr<float>(y), sizeof(float) * 2 * width);
  return out;
}

Image undistortMap(const Intrinsics& camera) {
  return undistortRectifyMap(camera, Eigen::Matrix3d::Identity(), camera.K, camera.width, camera.height);
}

RectificationMaps rectificationMaps(const StereoRig& rig, int width, int height) {
  require(rig.P1(0, 0) > 0 && rig.P2(0, 0) > 0, ErrorCode::InvalidArgument, "rectification map",
          "the rig is not rectified (P1/P2 unset): run cv::stereoRectify first");
  if (width == 0 && height == 0) {
    width = rig.left.width;
    height = rig.left.height;
  }
  RectificationMaps m;
  m.left = undistortRectifyMap(rig.left, rig.R1, rig.P1.leftCols<3>(), width, height);
  m.right = undistortRectifyMap(rig.right, rig.R2, rig.P2.leftCols<3>(), width, height);
  return m;
}

std::pair<Image, Image> splitMap(const Image& map) {
  validateImage(map, 2, "remap map");
  Image x(map.width(), map.height(), 1), y(map.width(), map.height(), 1);
  for (std::size_t i = 0; i < map.pixelCount(); ++i) {
    x.data()[i] = map.data()[2 * i];
    y.data()[i] = map.data()[2 * i + 1];
  }
  return {std::move(x), std::move(y)};
}

}  // namespace strand::geometry
