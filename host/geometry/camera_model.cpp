#include "strand/geometry/camera_model.hpp"

#include <Eigen/Dense>
#include <cmath>

#include "strand/error.hpp"

namespace strand::geometry {

Eigen::Vector2d distortNormalized(const std::array<double, 5>& d, const Eigen::Vector2d& xy,
                                  Eigen::Matrix2d* jacobian) {
  const double k1 = d[0], k2 = d[1], p1 = d[2], p2 = d[3], k3 = d[4];
  const double x = xy.x(), y = xy.y();
  const double r2 = x * x + y * y;
  const double radial = 1 + r2 * (k1 + r2 * (k2 + r2 * k3));
  const Eigen::Vector2d out(x * radial + 2 * p1 * x * y + p2 * (r2 + 2 * x * x),
                            y * radial + p1 * (r2 + 2 * y * y) + 2 * p2 * x * y);
  if (jacobian) {
    // d radial / d r2, so d radial / dx = 2 x dr.
    const double dr = k1 + r2 * (2 * k2 + 3 * k3 * r2);
    (*jacobian)(0, 0) = radial + 2 * x * x * dr + 2 * p1 * y + 6 * p2 * x;
    (*jacobian)(0, 1) = 2 * x * y * dr + 2 * p1 * x + 2 * p2 * y;
    (*jacobian)(1, 0) = 2 * x * y * dr + 2 * p1 * x + 2 * p2 * y;
    (*jacobian)(1, 1) = radial + 2 * y * y * dr + 6 * p1 * y + 2 * p2 * x;
  }
  return out;
}

Eigen::Vector2d undistortNormalized(const std::array<double, 5>& d, const Eigen::Vector2d& xyDistorted) {
  require(xyDistorted.allFinite(), ErrorCode::InvalidArgument, "undistort", "point is not finite");
  if (d == std::array<double, 5>{0, 0, 0, 0, 0}) return xyDistorted;
  Eigen::Vector2d xy = xyDistorted;
  for (int it = 0; it < 50; ++it) {
    Eigen::Matrix2d J;
    const Eigen::Vector2d r = distortNormalized(d, xy, &J) - xyDistorted;
    // A root on a folded branch (negative radial factor or Jacobian) is a
    // ray the lens cannot have imaged: not an inverse.
    if (r.norm() <= 1e-14 * (1 + xyDistorted.norm())) {
      const double r2 = xy.squaredNorm();
      if (1 + r2 * (d[0] + r2 * (d[1] + r2 * d[4])) > 0 && J.determinant() > 0) return xy;
      break;
    }
    const double det = J.determinant();
    if (!(std::abs(det) > 1e-12)) break;
    xy -= J.inverse() * r;
    if (!xy.allFinite()) break;
  }
  throw Error(ErrorCode::InvalidArgument, "undistort",
              "the distortion model cannot be inverted at this point (too far outside the calibrated field)");
}

Eigen::Vector2d pixelToNormalized(const Intrinsics& camera, const Eigen::Vector2d& uv) {
  const Eigen::Matrix3d& K = camera.K;
  const double y = (uv.y() - K(1, 2)) / K(1, 1);
  const double x = (uv.x() - K(0, 2) - K(0, 1) * y) / K(0, 0);
  return undistortNormalized(camera.distortion, Eigen::Vector2d(x, y));
}

Eigen::Vector2d normalizedToPixel(const Intrinsics& camera, const Eigen::Vector2d& xy) {
  const Eigen::Vector2d xd = distortNormalized(camera.distortion, xy);
  const Eigen::Matrix3d& K = camera.K;
  return {K(0, 0) * xd.x() + K(0, 1) * xd.y() + K(0, 2), K(1, 1) * xd.y() + K(1, 2)};
}

Eigen::Vector2d undistortPixel(const Intrinsics& camera, const Eigen::Vector2d& uv) {
  const Eigen::Vector2d xy = pixelToNormalized(camera, uv);
  const Eigen::Matrix3d& K = camera.K;
  return {K(0, 0) * xy.x() + K(0, 1) * xy.y() + K(0, 2), K(1, 1) * xy.y() + K(1, 2)};
}

double depthInView(const View& view, const Eigen::Vector3d& X) {
  return view.pose.R.row(2).dot(X) + view.pose.t.z();
}

bool tryProjectPixel(const View& view, const Eigen::Vector3d& X, Eigen::Vector2d* uv, Matrix23d* dUvdX) {
  const Eigen::Vector3d Xc = view.pose.R * X + view.pose.t;
  if (!(Xc.z() > 0) || !Xc.allFinite()) return false;
  const double iz = 1.0 / Xc.z();
  const Eigen::Vector2d xy(Xc.x() * iz, Xc.y() * iz);
  Eigen::Matrix2d Jd;
  const Eigen::Vector2d xd = distortNormalized(view.camera.distortion, xy, dUvdX ? &Jd : nullptr);
  const Eigen::Matrix3d& K = view.camera.K;
  *uv = Eigen::Vector2d(K(0, 0) * xd.x() + K(0, 1) * xd.y() + K(0, 2), K(1, 1) * xd.y() + K(1, 2));
  if (dUvdX) {
    Matrix23d dxy;
    dxy << iz, 0, -xy.x() * iz, 0, iz, -xy.y() * iz;
    *dUvdX = K.topLeftCorner<2, 2>() * Jd * dxy * view.pose.R;
  }
  return true;
}

Eigen::Vector2d projectPixel(const View& view, const Eigen::Vector3d& X, Matrix23d* dUvdX) {
  require(X.allFinite(), ErrorCode::InvalidArgument, "project", "point is not finite");
  Eigen::Vector2d uv;
  if (!tryProjectPixel(view, X, &uv, dUvdX)) {
    throw Error(ErrorCode::InvalidArgument, "project",
                "point is behind the camera (depth " + std::to_string(depthInView(view, X)) + " <= 0)");
  }
  return uv;
}

Eigen::Vector3d viewCentre(const View& view) {
  return -view.pose.R.transpose() * view.pose.t;
}

Eigen::Vector3d pixelRay(const View& view, const Eigen::Vector2d& uv) {
  const Eigen::Vector2d xy = pixelToNormalized(view.camera, uv);
  return (view.pose.R.transpose() * Eigen::Vector3d(xy.x(), xy.y(), 1.0)).normalized();
}

Matrix34d projectionMatrix(const View& view) {
  Matrix34d Rt;
  Rt << view.pose.R, view.pose.t;
  return view.camera.K * Rt;
}

void validateIntrinsics(const Intrinsics& camera, const std::string& what) {
  const Eigen::Matrix3d& K = camera.K;
  require(K.allFinite(), ErrorCode::InvalidArgument, what, "camera matrix is not finite");
  require(K(0, 0) > 0 && K(1, 1) > 0, ErrorCode::InvalidArgument, what,
          "camera matrix is singular (fx and fy must be > 0)");
  require(K(1, 0) == 0 && K(2, 0) == 0 && K(2, 1) == 0 && std::abs(K(2, 2) - 1) < 1e-12,
          ErrorCode::InvalidArgument, what, "camera matrix must be upper triangular with K(2,2) = 1");
  for (double c : camera.distortion) {
    require(std::isfinite(c), ErrorCode::InvalidArgument, what, "distortion coefficients are not finite");
  }
  require(camera.width >= 0 && camera.height >= 0, ErrorCode::InvalidArgument, what, "negative image size");
}

void validatePose(const Pose& pose, bool allowReflection, const std::string& what) {
  require(pose.R.allFinite() && pose.t.allFinite(), ErrorCode::InvalidArgument, what, "pose is not finite");
  const double orth = (pose.R.transpose() * pose.R - Eigen::Matrix3d::Identity()).norm();
  require(orth < 1e-6, ErrorCode::InvalidArgument, what,
          "rotation is not orthogonal (|R^T R - I| = " + std::to_string(orth) + ")");
  const double det = pose.R.determinant();
  require(det > 0 || allowReflection, ErrorCode::InvalidArgument, what,
          "rotation has determinant -1 (a reflection); only a mirror's virtual camera may have one");
}

Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d S;
  S << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return S;
}

Eigen::Matrix3d essentialMatrix(const Pose& rightFromLeft) {
  return skew(rightFromLeft.t) * rightFromLeft.R;
}

Eigen::Matrix3d fundamentalMatrix(const Intrinsics& left, const Intrinsics& right,
                                  const Pose& rightFromLeft) {
  const Eigen::Matrix3d F = right.K.inverse().transpose() * essentialMatrix(rightFromLeft) * left.K.inverse();
  const double n = F.norm();
  require(n > 0, ErrorCode::InvalidArgument, "fundamental matrix", "zero baseline: F is undefined");
  return F / n;
}

View leftView(const StereoRig& rig) {
  return View{rig.left, Pose{}};
}
View rightView(const StereoRig& rig) {
  return View{rig.right, rig.rightFromLeft};
}

void updateEpipolar(StereoRig& rig) {
  rig.E = essentialMatrix(rig.rightFromLeft);
  rig.F = fundamentalMatrix(rig.left, rig.right, rig.rightFromLeft);
}

void validateRig(const StereoRig& rig) {
  validateIntrinsics(rig.left, "left camera");
  validateIntrinsics(rig.right, "right camera");
  validatePose(rig.rightFromLeft, false, "rig extrinsics");
  require(rig.rightFromLeft.t.norm() > 0, ErrorCode::InvalidArgument, "rig extrinsics",
          "zero baseline: the two cameras coincide, so depth is undefined");
}

}  // namespace strand::geometry
