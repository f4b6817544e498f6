// Projection of 3-D curve samples and their (t, n, b) frames into the two
// views of a calibrated rig, with the 2x3 projection Jacobian, and the
// least-squares deprojection of a pair of 2-D displacements into one 3-D
// displacement (Jackson 2016, section 3.6.5, Eq. 3.16). Double precision:
// this is the reference the device stages (strand/projection.hpp) are
// tested against, and the API the suture tracker uses. The camera model
// itself (cv::projectPoints' pinhole + k1 k2 p1 p2 k3) is camera_model.hpp's
// tryProjectPixel; points come in the world frame of the Views (for a
// StereoRig, the left camera frame).
//
// Eq. 3.16, as read here (the text extraction garbles it): a 3-D update of
// the form dp = alpha t + beta n + gamma b projects, to first order, to
// dp_l = J_l dp = alpha (J_l t) + beta (J_l n) + gamma (J_l b) in the left
// view (likewise right); t_l = J_l t, n_l = J_l n, b_l = J_l b are the
// projected basis vectors. Stacking both views gives the over-determined
// 4x3 system
//   [J_l t  J_l n  J_l b]   [alpha]   [dp_l]
//   [J_r t  J_r n  J_r b] * [beta ] = [dp_r]
//                           [gamma]
// solved in the least-squares sense. Its rank is 3 unless the two rays are
// (nearly) one line, i.e. the point lies on the baseline.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <span>
#include <vector>

#include "strand/geometry/camera.hpp"
#include "strand/geometry/camera_model.hpp"
#include "strand/projection.hpp"
#include "strand/reproject.hpp"

namespace strand::geometry {

// A curve sample and its frame, world coordinates. t, n, b are expected
// orthonormal (the curve's tangent, normal and binormal); any linearly
// independent triple gives a well-defined deprojection.
struct CurveFrame {
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  Eigen::Vector3d tangent = Eigen::Vector3d::UnitX();
  Eigen::Vector3d normal = Eigen::Vector3d::UnitY();
  Eigen::Vector3d binormal = Eigen::Vector3d::UnitZ();
};

// A frame seen by one camera: pixel, J = d(u, v)/dX (world frame), camera
// depth, and the projected basis J t, J n, J b (pixels per world unit).
struct FrameProjection {
  Eigen::Vector2d pixel = Eigen::Vector2d::Zero();
  Matrix23d jacobian = Matrix23d::Zero();
  double depth = 0.0;
  Eigen::Vector2d tangent = Eigen::Vector2d::Zero();
  Eigen::Vector2d normal = Eigen::Vector2d::Zero();
  Eigen::Vector2d binormal = Eigen::Vector2d::Zero();
};

struct StereoFrameProjection {
  FrameProjection left, right;
};

// std::nullopt when the sample or its frame is not finite, or the point is
// not strictly in front of the camera (depth <= 0).
std::optional<FrameProjection> tryProjectFrame(const View& view, const CurveFrame& frame);
// The same, but throws InvalidArgument naming the point and its depth.
FrameProjection projectFrame(const View& view, const CurveFrame& frame);
StereoFrameProjection projectStereo(const View& left, const View& right, const CurveFrame& frame);
StereoFrameProjection projectStereo(const StereoRig& rig, const CurveFrame& frame);
// Every sample; throws on the first invalid one, naming its index and view.
std::vector<StereoFrameProjection> projectStereo(const StereoRig& rig, std::span<const CurveFrame> frames);

struct Deprojection {
  Eigen::Vector3d coefficients = Eigen::Vector3d::Zero();  // alpha, beta, gamma
  Eigen::Vector3d displacement = Eigen::Vector3d::Zero();  // alpha t + beta n + gamma b
  double residual = 0.0;                                   // |A c - d|, pixels
  double conditionNumber = 0.0;                            // sigma_max / sigma_min of A
};

// The 4x3 matrix A of Eq. 3.16.
Eigen::Matrix<double, 4, 3> deprojectionSystem(const StereoFrameProjection& projection);
// Least-squares solution of Eq. 3.16 (SVD). Throws InvalidArgument when
// sigma_min(A) <= rcond sigma_max(A) (the point is on the baseline, or the
// frame is degenerate) or the displacements are not finite.
Deprojection deproject(const StereoFrameProjection& projection, const CurveFrame& frame,
                       const Eigen::Vector2d& leftDisplacement, const Eigen::Vector2d& rightDisplacement,
                       double rcond = 1e-6);
Deprojection deproject(const StereoRig& rig, const CurveFrame& frame, const Eigen::Vector2d& leftDisplacement,
                       const Eigen::Vector2d& rightDisplacement, double rcond = 1e-6);

// The device stages' parameters (validated; reflections allowed, for a
// mirror's virtual camera).
ProjectionCamera toProjectionCamera(const View& view);
ProjectionParams toProjectionParams(const View& left, const View& right, double rcond = 1e-6);
ProjectionParams toProjectionParams(const StereoRig& rig, double rcond = 1e-6);
// Q of a rectified rig; throws InvalidArgument when it is unset or degenerate.
ReprojectParams toReprojectParams(const StereoRig& rig, float minDisparity = 0.0f);

}  // namespace strand::geometry
