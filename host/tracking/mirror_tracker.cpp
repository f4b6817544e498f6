#include "strand/tracking/mirror_tracker.hpp"

#include <utility>

namespace strand::tracking {

MirrorTracker::MirrorTracker(geometry::Intrinsics camera, geometry::PatternSpec pattern,
                             std::optional<geometry::MirrorParams> nominal,
                             geometry::MirrorCalibrationOptions options)
    : camera_(std::move(camera)), pattern_(pattern), nominal_(nominal), options_(options) {
  geometry::validatePattern(pattern_);
}

const geometry::MirrorCalibration& MirrorTracker::update(const std::vector<Eigen::Vector2d>& direct,
                                                         const std::vector<Eigen::Vector2d>& mirrored) {
  // The labelling is re-resolved every frame (a finder may label a later
  // frame differently); the start is the last estimate once there is one.
  const std::optional<geometry::MirrorParams> start =
      last_ ? std::optional<geometry::MirrorParams>(last_->params) : nominal_;
  last_ =
      geometry::calibrateMirrorFromGrid(camera_, pattern_, direct, mirrored, start, options_, &labelling_);
  return *last_;
}

}  // namespace strand::tracking
