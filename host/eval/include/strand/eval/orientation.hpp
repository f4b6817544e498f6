// Angle between two orientations (sign-free: v and -v are the same), in
// degrees, 0..90. atan2 of the cross and dot products stays accurate near
// 0, where acos of a normalised dot product loses ~0.03 deg to rounding.
#pragma once

#include <cmath>

namespace strand::eval {

inline double orientationErrorDeg(double ax, double ay, double bx, double by) {
  if ((ax == 0 && ay == 0) || (bx == 0 && by == 0)) return 90.0;
  const double cross = std::fabs(ax * by - ay * bx), dot = std::fabs(ax * bx + ay * by);
  return std::atan2(cross, dot) * 180.0 / 3.14159265358979323846;
}

}  // namespace strand::eval
