// Triangulation of one 3-D point from its pixels in two or more views:
// the linear DLT (the system cv::triangulatePoints solves) and a refinement
// that minimises the pixel reprojection error, distortion included, plus the
// first-order covariance of the refined point.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "strand/geometry/camera_model.hpp"

namespace strand::geometry {

// DLT on pixel projection matrices P_i (3x4) and pixels uv_i: the unit
// 4-vector X minimising |A X| with rows u P3 - P1, v P3 - P2 per view, exactly
// cv::triangulatePoints' system (no row scaling), so the two agree.
// Throws InvalidArgument on fewer than 2 views, mismatched sizes or
// non-finite input.
Eigen::Vector4d triangulateDltHomogeneous(const std::vector<Matrix34d>& P,
                                          const std::vector<Eigen::Vector2d>& uv);
// Dehomogenised DLT; throws InvalidArgument when the point is at infinity
// (|w| <= 1e-12 |X|: parallel rays).
Eigen::Vector3d triangulateDlt(const std::vector<Matrix34d>& P, const std::vector<Eigen::Vector2d>& uv);

struct TriangulationOptions {
  int maxIterations = 30;      // Levenberg-Marquardt iterations
  double tolerance = 1e-12;    // stop when |step| <= tolerance (|X| + tolerance)
  double minRayAngle = 1e-5;   // radians; smaller ray intersections are degenerate (parallel rays)
  bool requireInFront = true;  // throw when the result is behind a camera
};

struct TriangulatedPoint {
  Eigen::Vector3d X = Eigen::Vector3d::Zero();  // world frame
  double rmsReprojection = 0;                   // pixels, over all views and both coordinates
  double maxReprojection = 0;                   // largest per-view pixel distance
  double rayAngle = 0;                          // largest angle between two views' rays (radians)
  int iterations = 0;
  bool converged = false;
};

// Undistorts, checks the rays are not parallel (InvalidArgument otherwise),
// runs the DLT in normalised coordinates and refines X by Levenberg-Marquardt
// on the pixel reprojection error. With requireInFront, a point that lands
// behind any view is an InvalidArgument (a false match or a bad calibration).
TriangulatedPoint triangulate(const std::vector<View>& views, const std::vector<Eigen::Vector2d>& uv,
                              const TriangulationOptions& options = {});
// The left/right pair of a rig, in the left-camera frame.
TriangulatedPoint triangulate(const StereoRig& rig, const Eigen::Vector2d& uvLeft,
                              const Eigen::Vector2d& uvRight, const TriangulationOptions& options = {});

// First-order covariance of the refined point for isotropic pixel noise of
// standard deviation sigma: sigma^2 (J^T J)^-1, J the stacked 2x3 projection
// Jacobians at X. Throws InvalidArgument when J^T J is singular.
Eigen::Matrix3d triangulationCovariance(const std::vector<View>& views, const Eigen::Vector3d& X,
                                        double sigma);

}  // namespace strand::geometry
