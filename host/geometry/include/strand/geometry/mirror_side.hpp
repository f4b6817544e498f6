// Which of a catadioptric frame's two views is the mirror view, from the
// geometry alone: for a camera C and a pattern point X on the same side of
// a planar mirror (signed distances a, b from the plane, a b > 0), the
// mirror image X' = X - 2 b n satisfies |C - X'|^2 = |C - X|^2 + 4 a b, so
// the pattern seen in the mirror is always farther from the camera than the
// pattern seen directly. The handedness of the grid cannot tell the views
// apart: a rectangular grid is symmetric under a flip, so a mirrored grid
// is a valid grid with another labelling.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "strand/geometry/camera.hpp"
#include "strand/geometry/pattern.hpp"

namespace strand::geometry {

// The distance (pattern units) from the camera centre to the centre of the
// pattern detected at `pixels` (pattern.hpp's order, up to the grid's
// symmetries: the labelling with the lowest PnP residual is used). Throws
// InvalidArgument when the count does not match the grid or PnP fails.
double patternDistance(const Intrinsics& camera, const PatternSpec& pattern,
                       const std::vector<Eigen::Vector2d>& pixels);

struct MirrorSideCheck {
  double directDistance = 0;  // of the pattern in the region given as direct
  double mirrorDistance = 0;  // of the pattern in the region given as the mirror
  // The "direct" pattern is farther than the "mirror" one by more than the
  // margin: the two regions are the wrong way round.
  bool swapped = false;
};

// margin: a relative distance difference below it is undecided (a pattern
// close to the mirror plane gives nearly equal distances) and not swapped.
MirrorSideCheck checkMirrorSide(const Intrinsics& camera, const PatternSpec& pattern,
                                const std::vector<Eigen::Vector2d>& direct,
                                const std::vector<Eigen::Vector2d>& mirrored, double margin = 0.01);

}  // namespace strand::geometry
