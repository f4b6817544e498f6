// Grey levels along and across a needle axis, shared by the Hough and
// weighted RANSAC detectors: the shaft is a bright ridge, brighter on its
// axis than the tissue a few pixels to either side, which tells it from a
// bright tissue layer that is merely above the threshold.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cstdint>
#include <opencv2/core.hpp>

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

}  // namespace strand::tracking::needle
