#include "strand/tracking/needle/needle_detection.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "strand/error.hpp"

namespace strand::tracking::needle {

NeedleLine NeedleDetection::line() const {
  require(ok, ErrorCode::InvalidArgument, "needle detection", detector + " found no needle: " + reason);
  return lineFromSegment(entry, tip);
}

NeedleDetection noDetection(const std::string& detector, const std::string& reason) {
  NeedleDetection d;
  d.detector = detector;
  d.reason = reason;
  return d;
}

NeedleDetection straightDetection(const std::string& detector, const Eigen::Vector2d& entry,
                                  const Eigen::Vector2d& tip) {
  const NeedleLine line = lineFromSegment(entry, tip);
  NeedleDetection d;
  d.ok = true;
  d.detector = detector;
  d.entry = entry;
  d.tip = tip;
  d.angle = line.angle;
  d.shaft = {entry, tip};
  d.box = boxAround(d.shaft);
  return d;
}

Box boxAround(const std::vector<Eigen::Vector2d>& points) {
  require(!points.empty(), ErrorCode::InvalidArgument, "needle detection", "no points to box");
  Box b{points.front().x(), points.front().y(), points.front().x(), points.front().y()};
  for (const Eigen::Vector2d& p : points) {
    b.x0 = std::min(b.x0, p.x());
    b.y0 = std::min(b.y0, p.y());
    b.x1 = std::max(b.x1, p.x());
    b.y1 = std::max(b.y1, p.y());
  }
  return b;
}

double distanceToShaft(const std::vector<Eigen::Vector2d>& shaft, const Eigen::Vector2d& p) {
  require(shaft.size() >= 2, ErrorCode::InvalidArgument, "needle detection", "a shaft needs two points");
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i + 1 < shaft.size(); ++i) {
    const Eigen::Vector2d a = shaft[i], d = shaft[i + 1] - a;
    const double len2 = d.squaredNorm();
    double s = len2 > 0 ? (p - a).dot(d) / len2 : 0.0;
    const bool last = i + 2 == shaft.size();
    s = last ? std::max(0.0, s) : std::clamp(s, 0.0, 1.0);
    best = std::min(best, (a + s * d - p).norm());
  }
  return best;
}

}  // namespace strand::tracking::needle
