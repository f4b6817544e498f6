#include "strand/tracking/needle/needle_line.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "strand/error.hpp"

namespace strand::tracking::needle {

double wrapAngle(double radians) {
  double a = std::remainder(radians, 2.0 * std::numbers::pi);  // [-pi, pi]
  if (a <= -std::numbers::pi) a += 2.0 * std::numbers::pi;
  return a;
}

Eigen::Vector2d NeedleLine::direction() const {
  return {std::cos(angle), std::sin(angle)};
}

NeedleLine lineFromSegment(const Eigen::Vector2d& entry, const Eigen::Vector2d& tip) {
  const Eigen::Vector2d d = tip - entry;
  require(entry.allFinite() && tip.allFinite(), ErrorCode::InvalidArgument, "needle line",
          "non-finite point");
  require(d.norm() > 0.0, ErrorCode::InvalidArgument, "needle line", "entry and tip coincide");
  return {entry, std::atan2(d.y(), d.x()), d.norm()};
}

NeedleLine lineFromTip(const Eigen::Vector2d& tip, double angle, double entryRow) {
  const double s = std::sin(angle);
  require(std::abs(s) > 1e-9, ErrorCode::InvalidArgument, "needle line",
          "the needle axis is parallel to the entry row");
  NeedleLine line;
  line.angle = wrapAngle(angle);
  line.length = (tip.y() - entryRow) / s;
  line.entry = tip - line.length * line.direction();
  return line;
}

Box boundingBox(const NeedleLine& line, double margin) {
  const Eigen::Vector2d a = line.entry;
  const Eigen::Vector2d b = line.tip();
  return {std::min(a.x(), b.x()) - margin, std::min(a.y(), b.y()) - margin, std::max(a.x(), b.x()) + margin,
          std::max(a.y(), b.y()) + margin};
}

double intersectionOverUnion(const Box& a, const Box& b) {
  const double w = std::max(0.0, std::min(a.x1, b.x1) - std::max(a.x0, b.x0));
  const double h = std::max(0.0, std::min(a.y1, b.y1) - std::max(a.y0, b.y0));
  const double inter = w * h;
  const double uni = std::max(0.0, a.area()) + std::max(0.0, b.area()) - inter;
  return uni > 0.0 ? inter / uni : 0.0;
}

double detectionConfidence(const NeedleLine& detection, const NeedleLine& kinematic, double margin) {
  return intersectionOverUnion(boundingBox(detection, margin), boundingBox(kinematic, margin));
}

}  // namespace strand::tracking::needle
