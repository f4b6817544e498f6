#include "strand/eval/synthetic_lines.hpp"

#include <cmath>
#include <random>

namespace strand::eval {

Image renderLines(int width, int height, const std::vector<LineSpec>& lines, double background) {
  Image img(width, height, 1, static_cast<float>(background));
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      double v = background;
      for (const auto& l : lines) {
        // Signed distance to the line through (cx, cy) along angle.
        const double nx = -std::sin(l.angleRad), ny = std::cos(l.angleRad);
        const double d = (x - l.cx) * nx + (y - l.cy) * ny;
        v += l.amplitude * std::exp(-d * d / (2.0 * l.width * l.width));
      }
      img.at(x, y) = static_cast<float>(v);
    }
  }
  return img;
}

Image renderCircle(int width, int height, double cx, double cy, double r, double w, double amplitude,
                   double background) {
  Image img(width, height, 1, static_cast<float>(background));
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      const double d = std::hypot(x - cx, y - cy) - r;
      img.at(x, y) = static_cast<float>(background + amplitude * std::exp(-d * d / (2.0 * w * w)));
    }
  }
  return img;
}

void addNoise(Image& image, double sigma, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> n(0.0f, static_cast<float>(sigma));
  const std::size_t count = image.pixelCount() * static_cast<std::size_t>(image.channels());
  for (std::size_t i = 0; i < count; ++i) image.data()[i] += n(rng);
}

}  // namespace strand::eval
