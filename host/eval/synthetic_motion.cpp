#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "strand/error.hpp"
#include "strand/eval/synthetic_motion.hpp"

namespace strand::eval {
namespace {

// Separable Gaussian blur of one float plane, clamped borders.
void blurPlane(std::vector<double>& plane, int w, int h, double sigma) {
  if (sigma <= 0) return;
  const int r = static_cast<int>(std::ceil(3 * sigma));
  std::vector<double> taps(2 * r + 1);
  double sum = 0;
  for (int i = -r; i <= r; ++i) sum += taps[i + r] = std::exp(-0.5 * i * i / (sigma * sigma));
  for (double& t : taps) t /= sum;
  std::vector<double> tmp(plane.size());
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      double acc = 0;
      for (int i = -r; i <= r; ++i) acc += taps[i + r] * plane[y * w + std::clamp(x + i, 0, w - 1)];
      tmp[y * w + x] = acc;
    }
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      double acc = 0;
      for (int i = -r; i <= r; ++i) acc += taps[i + r] * tmp[std::clamp(y + i, 0, h - 1) * w + x];
      plane[y * w + x] = acc;
    }
}

}  // namespace

NeedleFlow makeNeedleFlow(const NeedleFlowScene& s) {
  require(s.width > 0 && s.height > 0, ErrorCode::InvalidArgument, "makeNeedleFlow", "size must be positive");
  require(s.length > 0 && s.bandWidth > 0, ErrorCode::InvalidArgument, "makeNeedleFlow",
          "band length and width must be positive");
  require(s.noise >= 0 && s.outlierFraction >= 0 && s.outlierFraction <= 1 && s.edgeSoftness >= 0,
          ErrorCode::InvalidArgument, "makeNeedleFlow",
          "noise, softness >= 0 and outlier fraction in [0, 1]");
  const int w = s.width, h = s.height;
  const double th = s.angleDeg * 3.14159265358979323846 / 180.0;
  NeedleFlow out;
  out.direction = {std::cos(th), std::sin(th)};
  out.tip = s.entry + s.length * out.direction;
  out.truth = motion::LabelMask(w, h);
  out.outliers = motion::LabelMask(w, h);
  std::vector<double> band(static_cast<std::size_t>(w) * h, 0.0);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const Eigen::Vector2d q = Eigen::Vector2d(x, y) - s.entry;
      const double along = q.dot(out.direction);
      const double across = q.x() * -out.direction.y() + q.y() * out.direction.x();
      const bool in = along >= 0 && along <= s.length && std::abs(across) <= 0.5 * s.bandWidth;
      out.truth.set(x, y, in);
      band[static_cast<std::size_t>(y) * w + x] = in ? 1.0 : 0.0;
    }
  }
  blurPlane(band, w, h, s.edgeSoftness);
  std::mt19937 rng(s.seed);
  std::normal_distribution<double> noise(0.0, 1.0);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  out.flow = Image(w, h, 2);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      Eigen::Vector2d f =
          s.tissue.at(x, y) + s.speed * band[static_cast<std::size_t>(y) * w + x] * out.direction;
      if (s.noise > 0) f += s.noise * Eigen::Vector2d(noise(rng), noise(rng));
      if (s.outlierFraction > 0 && unit(rng) < s.outlierFraction) {
        f = s.outlierMagnitude * Eigen::Vector2d(2 * unit(rng) - 1, 2 * unit(rng) - 1);
        out.outliers.set(x, y, true);
      }
      out.flow.at(x, y, 0) = static_cast<float>(f.x());
      out.flow.at(x, y, 1) = static_cast<float>(f.y());
    }
  }
  return out;
}

}  // namespace strand::eval
