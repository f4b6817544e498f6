// The needle as the trackers see it in the image: an entry point, an angle
// and an inserted length (the state of Chen Eq. 4.7 without the speed), and
// the bounding-box IoU that turns a detection's agreement with the
// kinematics into a confidence (§4.1.4).
#pragma once

#include <Eigen/Core>

namespace strand::tracking::needle {

// Wraps an angle in radians into (-pi, pi].
double wrapAngle(double radians);

// Entry point (pixels), angle of the insertion direction (radians,
// atan2(dy, dx) in image coordinates, y down) and inserted length (pixels).
struct NeedleLine {
  Eigen::Vector2d entry = Eigen::Vector2d::Zero();
  double angle = 0.0;
  double length = 0.0;

  Eigen::Vector2d direction() const;
  Eigen::Vector2d tip() const { return entry + length * direction(); }
};

// The line from entry to tip; InvalidArgument when they coincide.
NeedleLine lineFromSegment(const Eigen::Vector2d& entry, const Eigen::Vector2d& tip);

// The needle axis through `tip` at `angle`, cut by the entry row y = entryRow
// (the skin line under the transducer). The length is signed: negative while
// the tip is still above the entry row. InvalidArgument when the axis is
// parallel to the row.
NeedleLine lineFromTip(const Eigen::Vector2d& tip, double angle, double entryRow);

// Axis-aligned box in pixels, x0 <= x1, y0 <= y1.
struct Box {
  double x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  double area() const { return (x1 - x0) * (y1 - y0); }
};

// The box around the segment entry -> tip, grown by `margin` pixels on every
// side (so a vertical or horizontal needle still has an area).
Box boundingBox(const NeedleLine& line, double margin);

// Intersection over union; 0 when both boxes are empty.
double intersectionOverUnion(const Box& a, const Box& b);

// The adaptive-R confidence of an image detection: the IoU of its box with
// the kinematic estimate's box (both grown by `margin`).
double detectionConfidence(const NeedleLine& detection, const NeedleLine& kinematic, double margin = 10.0);

}  // namespace strand::tracking::needle
