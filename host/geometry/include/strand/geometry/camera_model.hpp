// The pinhole + distortion camera as a function: projection of 3-D points
// to pixels (with its Jacobian), back-projection of pixels to rays, and the
// two-view matrices E and F. Conventions are those of camera.hpp.
#pragma once

#include <Eigen/Core>
#include <array>
#include <string>

#include "strand/geometry/camera.hpp"

namespace strand::geometry {

using Matrix34d = Eigen::Matrix<double, 3, 4>;
using Matrix23d = Eigen::Matrix<double, 2, 3>;

// A camera looking at the world: intrinsics plus pose world -> camera
// (x_cam = R X + t). pose.R is orthogonal; det(R) = -1 is allowed and is a
// virtual camera seen in a planar mirror (a left-handed frame, mirror.hpp).
struct View {
  Intrinsics camera;
  Pose pose;
};

// OpenCV's distortion of normalised coordinates (x, y) = (X/Z, Y/Z):
// r2 = x^2 + y^2, radial = 1 + k1 r2 + k2 r2^2 + k3 r2^3,
// x_d = x radial + 2 p1 x y + p2 (r2 + 2 x^2), y_d = y radial + p1 (r2 + 2 y^2) + 2 p2 x y.
// jacobian (optional) receives d(x_d, y_d)/d(x, y).
Eigen::Vector2d distortNormalized(const std::array<double, 5>& d, const Eigen::Vector2d& xy,
                                  Eigen::Matrix2d* jacobian = nullptr);
// Inverse of distortNormalized by Newton's method to 1e-14; throws
// InvalidArgument where the model is not invertible (far outside the image).
Eigen::Vector2d undistortNormalized(const std::array<double, 5>& d, const Eigen::Vector2d& xyDistorted);

// Pixel -> undistorted normalised coordinates, and the reverse.
Eigen::Vector2d pixelToNormalized(const Intrinsics& camera, const Eigen::Vector2d& uv);
Eigen::Vector2d normalizedToPixel(const Intrinsics& camera, const Eigen::Vector2d& xy);
// Pixel -> the pixel an ideal (distortion-free) camera with the same K sees;
// F and the DLT work on these.
Eigen::Vector2d undistortPixel(const Intrinsics& camera, const Eigen::Vector2d& uv);

// Depth of X along the view's optical axis (z of R X + t).
double depthInView(const View& view, const Eigen::Vector3d& X);
// Projects X (world frame) to pixels, distortion included. dUvdX (optional)
// receives the 2x3 Jacobian. Throws InvalidArgument when X is not strictly
// in front of the camera (depth <= 0) or not finite.
Eigen::Vector2d projectPixel(const View& view, const Eigen::Vector3d& X, Matrix23d* dUvdX = nullptr);
// The same without throwing: false when X is behind the camera.
bool tryProjectPixel(const View& view, const Eigen::Vector3d& X, Eigen::Vector2d* uv,
                     Matrix23d* dUvdX = nullptr);
// Camera centre in the world frame (-R^T t).
Eigen::Vector3d viewCentre(const View& view);
// Unit direction (world frame) of the ray through pixel uv.
Eigen::Vector3d pixelRay(const View& view, const Eigen::Vector2d& uv);
// K [R | t]: the pinhole projection matrix (distortion excluded).
Matrix34d projectionMatrix(const View& view);

// Throws InvalidArgument naming `what` unless K is finite, upper triangular
// with fx, fy > 0 and K(2,2) = 1, and the distortion is finite.
void validateIntrinsics(const Intrinsics& camera, const std::string& what);
// Throws InvalidArgument unless R is orthogonal (to 1e-6) with det +1 (or
// det -1 when allowReflection) and t is finite.
void validatePose(const Pose& pose, bool allowReflection, const std::string& what);

// [v]x, the cross-product matrix.
Eigen::Matrix3d skew(const Eigen::Vector3d& v);
// E = [t]x R for x_right = R x_left + t (x_r^T E x_l = 0 in normalised coordinates).
Eigen::Matrix3d essentialMatrix(const Pose& rightFromLeft);
// F = K_r^-T E K_l^-1 (x_r^T F x_l = 0 in undistorted pixels), scaled to unit Frobenius norm.
Eigen::Matrix3d fundamentalMatrix(const Intrinsics& left, const Intrinsics& right, const Pose& rightFromLeft);

// The rig's cameras as Views in the left-camera frame.
View leftView(const StereoRig& rig);
View rightView(const StereoRig& rig);
// Fills rig.E and rig.F from the intrinsics and rightFromLeft.
void updateEpipolar(StereoRig& rig);
// Intrinsics, a proper rotation and a non-zero baseline; throws InvalidArgument.
void validateRig(const StereoRig& rig);

}  // namespace strand::geometry
