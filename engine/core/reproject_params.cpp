#include <Eigen/Core>
#include <Eigen/SVD>
#include <cmath>
#include <string>

#include "strand/error.hpp"
#include "strand/reproject.hpp"

namespace strand {

void ReprojectParams::validate(int width, int height) const {
  const std::string ctx = "reproject";
  for (double v : q) {
    require(std::isfinite(v), ErrorCode::InvalidArgument, ctx, "Q has a non-finite entry");
  }
  require(std::isfinite(minDisparity), ErrorCode::InvalidArgument, ctx,
          "minDisparity must be finite, got " + std::to_string(minDisparity));
  require(q[14] != 0.0, ErrorCode::InvalidArgument, ctx,
          "Q(3,2) is zero: W does not depend on the disparity, so there is no depth (is the rig rectified?)");
  const Eigen::Matrix4d Q = Eigen::Map<const Eigen::Matrix<double, 4, 4, Eigen::RowMajor>>(q.data());
  const Eigen::Vector4d s = Eigen::JacobiSVD<Eigen::Matrix4d>(Q).singularValues();
  require(s(0) > 0.0 && s(3) > 1e-12 * s(0), ErrorCode::InvalidArgument, ctx,
          "Q is singular (singular values " + std::to_string(s(0)) + " .. " + std::to_string(s(3)) +
              "); expected the matrix of cv::stereoRectify");
  // Pixel coordinates go to the device as floats.
  require(width <= (1 << 24) && height <= (1 << 24), ErrorCode::InvalidArgument, ctx, "image is too large");
}

}  // namespace strand
