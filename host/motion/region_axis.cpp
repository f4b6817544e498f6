#include <Eigen/Dense>
#include <cmath>

#include "strand/error.hpp"
#include "strand/motion/region_axis.hpp"

namespace strand::motion {

const char* toString(AxisStatus status) {
  switch (status) {
    case AxisStatus::Ok:
      return "ok";
    case AxisStatus::Empty:
      return "empty";
    case AxisStatus::Degenerate:
      return "degenerate";
    case AxisStatus::NoTip:
      return "no-tip";
  }
  return "?";
}

RegionAxis regionAxis(const LabelMask& region, const Eigen::Vector2d& reference) {
  require(reference.allFinite(), ErrorCode::InvalidArgument, "regionAxis",
          "reference direction must be finite");
  RegionAxis out;
  // Raw moments of integer coordinates are exact in double, so a symmetric
  // region gives exactly equal variances.
  double n = 0, sx = 0, sy = 0, sxx = 0, syy = 0, sxy = 0;
  for (int y = 0; y < region.height(); ++y) {
    for (int x = 0; x < region.width(); ++x) {
      if (!region.at(x, y)) continue;
      n += 1;
      sx += x;
      sy += y;
      sxx += static_cast<double>(x) * x;
      syy += static_cast<double>(y) * y;
      sxy += static_cast<double>(x) * y;
    }
  }
  out.area = static_cast<std::size_t>(n);
  if (n == 0) return out;
  out.centroid = {sx / n, sy / n};
  Eigen::Matrix2d cov;
  cov(0, 0) = sxx / n - out.centroid.x() * out.centroid.x();
  cov(1, 1) = syy / n - out.centroid.y() * out.centroid.y();
  cov(0, 1) = cov(1, 0) = sxy / n - out.centroid.x() * out.centroid.y();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(cov);
  const double major = std::max(0.0, eig.eigenvalues()(1)), minor = std::max(0.0, eig.eigenvalues()(0));
  out.majorStd = std::sqrt(major);
  out.minorStd = std::sqrt(minor);
  // No principal direction: a single pixel, or equal variances (up to the
  // rounding of the centred moments).
  if (major <= 1e-12 || major - minor <= 1e-9 * major) {
    out.status = AxisStatus::Degenerate;
    return out;
  }
  Eigen::Vector2d d = eig.eigenvectors().col(1).normalized();
  const double along = d.dot(reference);
  out.oriented = reference.norm() > 0 && along != 0;
  if (out.oriented) {
    if (along < 0) d = -d;
  } else if (d.x() < 0 || (d.x() == 0 && d.y() < 0)) {
    d = -d;
  }
  out.direction = d;

  // March from the centroid along the axis in 0.05 px steps (nearest pixel),
  // up to the image diagonal: find the first region pixel, then the first
  // sample after it that is outside.
  const double step = 0.05;
  const double reach = std::hypot(region.width(), region.height());
  auto inside = [&](double t) {
    const Eigen::Vector2d p = out.centroid + t * d;
    const long x = std::lround(p.x()), y = std::lround(p.y());
    return x >= 0 && y >= 0 && x < region.width() && y < region.height() &&
           region.at(static_cast<int>(x), static_cast<int>(y));
  };
  const long steps = static_cast<long>(std::ceil(reach / step));
  long i = 0;
  while (i <= steps && !inside(i * step)) ++i;
  if (i > steps) {
    out.status = AxisStatus::NoTip;
    return out;
  }
  while (i <= steps && inside(i * step)) ++i;
  // i is the first outside sample; the boundary lies half a step before it.
  out.tip = out.centroid + (i - 0.5) * step * d;
  out.status = AxisStatus::Ok;
  return out;
}

}  // namespace strand::motion
