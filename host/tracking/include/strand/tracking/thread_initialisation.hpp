// Stereo initialisation of the suture thread (Jackson 2016, section 3.5,
// Eq. 3.3-3.4, Fig. 3.3): pixel growth (thread_growth.hpp) runs in the left
// and right segmented images at once, from a matched seed pair. Once a
// growing front is matchDistancePx (path length) from the matched point it
// grew from, it is matched with the other image's front of the same parent
// under the epipolar constraint of Eq. 3.4 (geometry/epipolar.hpp, the
// rig's F on undistorted pixels); a matched pair gets that point as its
// parent and its cost is reset to 0, so the growth restarts there and the
// branches of the parent tree stay apart. The longest path of the tree is
// triangulated (geometry/triangulation.hpp) and fitted (thread_fit.hpp)
// with a number of control points that follows its length.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <vector>

#include "strand/geometry/camera.hpp"
#include "strand/image.hpp"
#include "strand/tracking/thread_curve.hpp"
#include "strand/tracking/thread_growth.hpp"

namespace strand::tracking {

struct ThreadInitialisationOptions {
  GrowthOptions growth;             // Eq. 3.3 / Algorithm 2 in each image
  double matchDistancePx = 4.0;     // path length from the last match before the fronts match
  double maxEpipolarErrorPx = 1.5;  // Eq. 3.4: |x_l - x_l'| + |x_r - x_r'| at most this
  // Eq. 3.3's V is taken relative to the ridge's strength at the last match
  // (a thread is weaker where it is farther or thinner), but to no less
  // than this share of the seed's: the tissue's weaker texture ridges stay
  // as costly as with V relative to the seed alone.
  double minRelativeStrength = 0.5;
  // The automatic seed's epipolar line may run at most this far along each
  // right ridge it meets (where the thread lies along the epipolar lines,
  // the match is ambiguous).
  double maxSeedSpanPx = 6.0;
  double mmPerControlPoint = 8.0;  // the fit's control points: length / this (at least 4)
  double minCurveMm = 10.0;        // shorter chains give no curve
  int maxCurves = 1;               // how many chains (longest first) become curves
  void validate() const;
};

struct StereoThreadPoint {
  Eigen::Vector2d left, right;  // pixels (raw, distorted images)
  Eigen::Vector3d pointMm;      // triangulated, left camera frame
  int parent = -1;              // the match it grew from; -1 for the seed
  bool acrossEpipolar = false;  // the thread crosses the epipolar line here: sub-pixel depth
};

struct ThreadInitialisation {
  std::vector<StereoThreadPoint> points;  // the parent tree, [0] the seed pair
  std::vector<std::vector<int>> chains;   // ordered indices into points, longest first
  std::vector<ThreadCurve> curves;        // one per chain
  std::vector<double> fitRmsMm;           // the fit's residual, per curve
};

// The strongest left ridge pixel (normalised V >= minVesselness, a 3x3
// maximum) whose epipolar line meets at least one ridge in the right image
// and every one across it (running at most maxSeedSpanPx along it).
// initialiseThread tries each of those ridges as the seed's match and keeps
// the one whose growth matches the most points. A user seed is treated
// alike, so it is best placed where the thread crosses the epipolar lines.
// InvalidArgument when there is none.
Eigen::Vector2i automaticThreadSeed(const geometry::StereoRig& rig, const Image& leftV, const Image& rightV,
                                    const ThreadInitialisationOptions& options = {});

// Grows, matches and fits from a left seed pixel (the automatic seed when
// none is given). InvalidArgument when the seed is outside the image, on no
// ridge, has no epipolar match, or nothing long enough grows from it.
ThreadInitialisation initialiseThread(const geometry::StereoRig& rig, const Image& leftV, const Image& rightV,
                                      std::optional<Eigen::Vector2i> leftSeed = std::nullopt,
                                      const ThreadInitialisationOptions& options = {});

}  // namespace strand::tracking
