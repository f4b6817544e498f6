// What every needle detector (Hough, weighted RANSAC, flow) reports for one
// frame: the tip, the entry point on the skin row, the angle of the line
// between them and a bounding box, or ok = false with a reason, so that the
// tracker can count dropout instead of fusing a wrong tip.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "strand/tracking/needle/needle_line.hpp"

namespace strand::tracking::needle {

struct NeedleDetection {
  bool ok = false;
  std::string detector;                           // "hough", "ransac", ...
  std::string reason;                             // why not ok, or why a fallback was taken; empty otherwise
  Eigen::Vector2d tip = Eigen::Vector2d::Zero();  // px
  Eigen::Vector2d entry = Eigen::Vector2d::Zero();  // px, on the entry row
  double angle = 0.0;                               // radians, entry -> tip, atan2(dy, dx)
  Box box;                                          // around the detected shaft, px
  // The detected shaft from the entry to the tip (two points for a straight
  // line, a polyline for a curve): the band the next frame's candidates
  // must stay in.
  std::vector<Eigen::Vector2d> shaft;
  bool fellBack = false;  // a curve detector that returned its straight-line fallback

  // The measurement the filter takes: entry, angle, length entry -> tip.
  // InvalidArgument when not ok.
  NeedleLine line() const;
};

// ok = false from `detector` because of `reason`.
NeedleDetection noDetection(const std::string& detector, const std::string& reason);

// An ok detection of the straight shaft entry -> tip, its box around both.
NeedleDetection straightDetection(const std::string& detector, const Eigen::Vector2d& entry,
                                  const Eigen::Vector2d& tip);

// The box around a polyline; InvalidArgument when it is empty.
Box boxAround(const std::vector<Eigen::Vector2d>& points);

// Distance from p to the polyline, its last segment extended beyond the end
// as a ray (the needle advances along it); InvalidArgument with < 2 points.
double distanceToShaft(const std::vector<Eigen::Vector2d>& shaft, const Eigen::Vector2d& p);

}  // namespace strand::tracking::needle
