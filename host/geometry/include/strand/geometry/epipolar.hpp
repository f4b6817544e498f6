// Epipolar matching (Jackson 2016, Eq. 3.4): a candidate pair of points is
// moved the least distance onto a pair of corresponding epipolar lines
// (Hartley & Sturm 1997, "Triangulation"; the algorithm of
// cv::correctMatches), and the distance moved is the epipolar error that
// decides whether the pair is a match.
//
// F is the left -> right fundamental matrix: x_r^T F x_l = 0 in undistorted
// pixel coordinates (camera_model.hpp: undistortPixel). It is the F that
// cv::stereoCalibrate and fundamentalMatrix() produce.
#pragma once

#include <Eigen/Core>
#include <vector>

namespace strand::geometry {

struct CorrectedMatch {
  Eigen::Vector2d left;      // corrected left point (on its epipolar line)
  Eigen::Vector2d right;     // corrected right point
  double distanceLeft = 0;   // |x_l - x_l'| in pixels
  double distanceRight = 0;  // |x_r - x_r'|
  double epipolarError = 0;  // distanceLeft + distanceRight: the cost of Eq. 3.4
  double squaredError = 0;   // distanceLeft^2 + distanceRight^2: what Hartley-Sturm minimises
};

// Checks F and brings it to rank 2: throws InvalidArgument when F is not
// finite, is zero, has rank < 2 (singular: sigma2/sigma1 < 1e-10) or is not
// a fundamental matrix (rank 3: sigma3/sigma1 > 1e-6). Returns F / |F| with
// its smallest singular value set to 0.
Eigen::Matrix3d checkedFundamental(const Eigen::Matrix3d& F);

// The optimal (least sum of squared distances) correction of one pair.
CorrectedMatch correctMatch(const Eigen::Matrix3d& F, const Eigen::Vector2d& left,
                            const Eigen::Vector2d& right);
std::vector<CorrectedMatch> correctMatches(const Eigen::Matrix3d& F, const std::vector<Eigen::Vector2d>& left,
                                           const std::vector<Eigen::Vector2d>& right);

// Eq. 3.4's test: true when the corrected pair moved at most maxError pixels
// in total (epipolarError <= maxError). `out` (optional) gets the correction.
bool isEpipolarMatch(const Eigen::Matrix3d& F, const Eigen::Vector2d& left, const Eigen::Vector2d& right,
                     double maxError, CorrectedMatch* out = nullptr);

// The right-image epipolar line F x_l as (a, b, c) with a^2 + b^2 = 1, so
// that a u + b v + c is the signed pixel distance of (u, v) from it.
Eigen::Vector3d epipolarLineRight(const Eigen::Matrix3d& F, const Eigen::Vector2d& left);
// First-order (Sampson) approximation of squaredError, for cheap screening.
double sampsonError(const Eigen::Matrix3d& F, const Eigen::Vector2d& left, const Eigen::Vector2d& right);

}  // namespace strand::geometry
