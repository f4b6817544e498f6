// Follows a planar mirror from frame to frame while the calibration pattern
// is visible in both views: each frame re-runs the mirror calibration
// (geometry/mirror_calibration.hpp), starting from the last estimate.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <vector>

#include "strand/geometry/mirror_calibration.hpp"

namespace strand::tracking {

// Per-frame re-calibration while the pattern is visible: the first update
// starts from `nominal` (or the closed form), later ones from the last
// estimate.
class MirrorTracker {
 public:
  MirrorTracker(geometry::Intrinsics camera, geometry::PatternSpec pattern,
                std::optional<geometry::MirrorParams> nominal = std::nullopt,
                geometry::MirrorCalibrationOptions options = {});
  const geometry::MirrorCalibration& update(const std::vector<Eigen::Vector2d>& direct,
                                            const std::vector<Eigen::Vector2d>& mirrored);
  const std::optional<geometry::MirrorCalibration>& last() const { return last_; }
  int labelling() const { return labelling_; }  // gridSymmetries index of the last update

 private:
  geometry::Intrinsics camera_;
  geometry::PatternSpec pattern_;
  std::optional<geometry::MirrorParams> nominal_;
  geometry::MirrorCalibrationOptions options_;
  int labelling_ = -1;
  std::optional<geometry::MirrorCalibration> last_;
};

}  // namespace strand::tracking
