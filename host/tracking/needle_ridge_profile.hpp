// Grey levels along and across a needle axis, shared by the Hough and
// weighted RANSAC detectors: the shaft is a bright ridge, brighter on its
// axis than the tissue a few pixels to either side, which tells it from a
// bright tissue layer that is merely above the threshold.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <vector>

namespace strand::tracking::needle {

// Bilinear grey level of a CV_8UC1 image (at least 2x2) at p; -1 outside.
inline double bilinearAt(const cv::Mat& image, const Eigen::Vector2d& p) {
  const double x = p.x(), y = p.y();
  if (!(x >= 0 && y >= 0 && x <= image.cols - 1 && y <= image.rows - 1)) return -1.0;
  const int x0 = std::min(static_cast<int>(x), image.cols - 2),
            y0 = std::min(static_cast<int>(y), image.rows - 2);
  const double fx = x - x0, fy = y - y0;
  const auto at = [&](int r, int c) { return static_cast<double>(image.at<std::uint8_t>(r, c)); };
  return (1 - fy) * ((1 - fx) * at(y0, x0) + fx * at(y0, x0 + 1)) +
         fy * ((1 - fx) * at(y0 + 1, x0) + fx * at(y0 + 1, x0 + 1));
}

// Across the axis at p (unit normal n): the maximum within ±halfWidth
// (`peak`) and the mean at halfWidth + 2.5 .. halfWidth + 5.5 px to either
// side (`sides`); false when p is outside the image.
struct RidgeSample {
  double peak = -1.0, sides = 0.0;
  double contrast() const { return peak - sides; }
};

inline bool ridgeAt(const cv::Mat& image, const Eigen::Vector2d& p, const Eigen::Vector2d& n,
                    double halfWidth, RidgeSample& out) {
  constexpr double kStep = 0.5;
  if (bilinearAt(image, p) < 0) return false;
  out.peak = -1.0;
  for (double o = -halfWidth; o <= halfWidth + 1e-9; o += kStep)
    out.peak = std::max(out.peak, bilinearAt(image, p + o * n));
  const double near = halfWidth + 2.5, far = near + 3.0;
  double sum = 0.0;
  int count = 0;
  for (double o = near; o <= far + 1e-9; o += 1.0)
    for (double sign : {-1.0, 1.0}) {
      const double v = bilinearAt(image, p + sign * o * n);
      if (v >= 0) {
        sum += v;
        ++count;
      }
    }
  out.sides = count > 0 ? sum / count : 0.0;
  return true;
}

// The median ridge peak of samples(s) for s in [from, to] every 0.5 px (the
// shaft's typical brightness); 0 when none is inside the image.
inline double medianPeak(const std::function<bool(double, RidgeSample&)>& sampleAt, double from, double to) {
  std::vector<double> peaks;
  for (double s = from; s <= to + 1e-9; s += 0.5) {
    RidgeSample r;
    if (sampleAt(s, r)) peaks.push_back(r.peak);
  }
  if (peaks.empty()) return 0.0;
  const auto mid = peaks.begin() + static_cast<std::ptrdiff_t>(peaks.size() / 2);
  std::nth_element(peaks.begin(), mid, peaks.end());
  return *mid;
}

// The median ridge contrast (peak - sides) of sampleAt(s) for s in
// [from, to] every 0.5 px; 0 when none is inside the image.
inline double medianContrast(const std::function<bool(double, RidgeSample&)>& sampleAt, double from,
                             double to) {
  std::vector<double> contrasts;
  for (double s = from; s <= to + 1e-9; s += 0.5) {
    RidgeSample r;
    if (sampleAt(s, r)) contrasts.push_back(r.contrast());
  }
  if (contrasts.empty()) return 0.0;
  const auto mid = contrasts.begin() + static_cast<std::ptrdiff_t>(contrasts.size() / 2);
  std::nth_element(contrasts.begin(), mid, contrasts.end());
  return *mid;
}

// Whether the bright structure at p is a line that runs across the axis
// (a tissue interface crossing it past the tip) rather than along it: the
// mean grey level over ±halfLength px through p is compared along the axis
// direction u and along directions every 15°; a crossing is a direction more
// than maxAngle (radians) from u that is `margin` brighter than u's. A
// blob (the tip) is as bright every way and is no crossing.
inline bool crossesAxis(const cv::Mat& image, const Eigen::Vector2d& p, const Eigen::Vector2d& u,
                        double halfLength, double maxAngle, double margin) {
  const auto meanAlong = [&](const Eigen::Vector2d& d) {
    double sum = 0.0;
    int count = 0;
    for (double t = -halfLength; t <= halfLength + 1e-9; t += 1.0) {
      const double v = bilinearAt(image, p + t * d);
      if (v >= 0) {
        sum += v;
        ++count;
      }
    }
    return count > 0 ? sum / count : 0.0;
  };
  const double alongAxis = meanAlong(u);
  const double axisAngle = std::atan2(u.y(), u.x());
  constexpr double kPi = 3.14159265358979323846;
  for (int k = 0; k < 12; ++k) {
    const double angle = k * kPi / 12.0;
    double off = std::remainder(angle - axisAngle, kPi);  // lines have no sign
    if (std::abs(off) <= maxAngle) continue;
    if (meanAlong({std::cos(angle), std::sin(angle)}) > alongAxis + margin) return true;
  }
  return false;
}

}  // namespace strand::tracking::needle
