// The needle's axis and tip from the moving region (Chen, CMU thesis,
// section 4.1.3): the region's first principal component through its
// centroid, oriented to the side closest to a reference direction (the
// insertion direction from the kinematics), and the tip where that axis,
// followed from the centroid, leaves the region.
#pragma once

#include <Eigen/Core>
#include <cstddef>

#include "strand/motion/label_mask.hpp"

namespace strand::motion {

enum class AxisStatus {
  Ok,
  Empty,       // no pixel in the region: nothing is reported
  Degenerate,  // one pixel, or an isotropic region (equal principal
               // variances): no principal direction exists
  NoTip,       // an axis exists, but the ray from the centroid meets no
               // region pixel (a region whose centroid lies outside it and
               // that the ray misses)
};
const char* toString(AxisStatus status);

struct RegionAxis {
  AxisStatus status = AxisStatus::Empty;
  std::size_t area = 0;
  // Mean pixel position (pixel coordinates, (0, 0) = centre of the top-left
  // pixel).
  Eigen::Vector2d centroid{0, 0};
  // Unit principal axis; sign chosen so that direction . reference >= 0.
  // With a zero reference the sign is canonical (x > 0, or y > 0 when x = 0)
  // and `oriented` is false.
  Eigen::Vector2d direction{0, 0};
  bool oriented = false;
  // Where the axis leaves the region: the midpoint between the last sample
  // inside a region pixel and the first one outside (0.05 px steps, nearest
  // pixel), starting from the first region pixel the ray meets.
  Eigen::Vector2d tip{0, 0};
  // Square roots of the covariance eigenvalues (pixels): spread along and
  // across the axis. Their ratio says how line-like the region is.
  double majorStd = 0;
  double minorStd = 0;

  bool valid() const { return status == AxisStatus::Ok; }
};

// Throws InvalidArgument for a non-finite reference.
RegionAxis regionAxis(const LabelMask& region, const Eigen::Vector2d& reference);

}  // namespace strand::motion
