// Calibration of the mirror (theta, phi, r) from a pattern seen directly
// and in the mirror (Jackson 2016, Eqs. 4.3-4.8).
//
// The pattern's pose G_lo (pattern -> camera) comes from the direct view
// (cv::solvePnP); its mirror image is seen at G G_lo X (Eq. 4.3). The
// parameters x = (theta, phi, r) minimise the pixel distance between the
// mirrored detections and their prediction, either
//  - by the thesis' Gauss-Newton step x' = x + lambda J^+ (P'_measured - P'_estimated)
//    (Eq. 4.8, J^+ the pseudo-inverse, lambda the step scale), or
//  - by Levenberg-Marquardt (the default).
// With refinePose (default) the pattern pose is refined with x from both
// views at once, which removes the depth error of a single-view pose; without
// it the pose stays the direct view's, as in the thesis.
//
// It starts from a nominal set-up (e.g. theta = 0, phi = 45 deg, r = d) or,
// when none is given, from a closed-form estimate: the pattern's pose in each
// view (PnP) gives every point X and its mirror image X', and
// n ~ mean(X' - X), d = mean(n . (X + X') / 2). tracking::MirrorTracker
// re-runs it on every frame from the previous estimate.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "strand/geometry/mirror.hpp"
#include "strand/geometry/pattern.hpp"

namespace strand::geometry {

enum class MirrorSolver { GaussNewton, LevenbergMarquardt };

struct MirrorCalibrationOptions {
  MirrorSolver solver = MirrorSolver::LevenbergMarquardt;
  double stepScale = 1.0;  // lambda of Eq. 4.8 (Gauss-Newton only), in (0, 1]
  int maxIterations = 100;
  double tolerance = 1e-12;         // converged when the scaled step is below it
  bool refinePose = true;           // refine the pattern pose from both views
  double maxConditionNumber = 1e9;  // of the column-scaled normal matrix; above it: ill-conditioned
};

struct MirrorCalibration {
  MirrorParams params;
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();
  double distance = 0;
  Eigen::Matrix4d G = Eigen::Matrix4d::Identity();
  Pose patternPose;                                  // pattern -> camera
  MirrorParams initial;                              // where the solver started
  double rmsDirect = 0;                              // px, direct-view residual
  double rmsMirror = 0;                              // px, mirror-view residual
  double rms = 0;                                    // px, over the residuals the solver minimised
  Eigen::Vector3d stdDev = Eigen::Vector3d::Zero();  // first-order std of (theta, phi, r) from the residual
  double conditionNumber = 0;                        // of the column-scaled normal matrix at the start
  int iterations = 0;
  bool converged = false;
};

// pattern: points in the pattern frame; direct[i] and mirrored[i]: pixels of
// point i seen directly and in the mirror (frame pixels, distortion
// included). Needs >= 4 points. Throws InvalidArgument on too few or
// mismatched points, a failed pose, a mirror image behind the camera, or an
// ill-conditioned problem. Not converging is reported, not thrown.
MirrorCalibration calibrateMirror(const Intrinsics& camera, const std::vector<Eigen::Vector3d>& pattern,
                                  const std::vector<Eigen::Vector2d>& direct,
                                  const std::vector<Eigen::Vector2d>& mirrored,
                                  const std::optional<MirrorParams>& initial = std::nullopt,
                                  const MirrorCalibrationOptions& options = {});

// The closed-form estimate described above (PnP in both views).
MirrorParams estimateMirror(const Intrinsics& camera, const std::vector<Eigen::Vector3d>& pattern,
                            const std::vector<Eigen::Vector2d>& direct,
                            const std::vector<Eigen::Vector2d>& mirrored);

// A grid detected in the mirror is labelled up to the grid's symmetries
// (the finder cannot tell a mirrored grid's first point). Tries each
// relabelling of `mirrored` (pattern.hpp: gridSymmetries) and keeps the one
// with the lowest residual; *labelling receives its index.
MirrorCalibration calibrateMirrorFromGrid(const Intrinsics& camera, const PatternSpec& pattern,
                                          const std::vector<Eigen::Vector2d>& direct,
                                          const std::vector<Eigen::Vector2d>& mirrored,
                                          const std::optional<MirrorParams>& initial = std::nullopt,
                                          const MirrorCalibrationOptions& options = {},
                                          int* labelling = nullptr);

}  // namespace strand::geometry
