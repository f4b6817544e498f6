// Orientation helpers for direction tests.
#pragma once

#include <algorithm>
#include <cmath>

namespace strand::test {

constexpr double kPi = 3.14159265358979323846;

// Angle in degrees between two orientations (sign-free, 0..90).
inline double orientationErrorDeg(double ax, double ay, double bx, double by) {
  const double na = std::hypot(ax, ay), nb = std::hypot(bx, by);
  if (na == 0 || nb == 0) return 90.0;
  const double c = std::min(1.0, std::fabs(ax * bx + ay * by) / (na * nb));
  return std::acos(c) * 180.0 / kPi;
}

}  // namespace strand::test
