#include "strand/io/flow_visualize.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#include "strand/error.hpp"
#include "strand/io/flo_io.hpp"

namespace strand::io {
namespace {

constexpr float kPi = 3.14159265f;

// The benchmark's wheel: red-yellow-green-cyan-blue-magenta segments with
// 15, 6, 4, 11, 13 and 6 steps (chosen for perceptual uniformity).
std::vector<std::array<float, 3>> makeWheel() {
  const int ry = 15, yg = 6, gc = 4, cb = 11, bm = 13, mr = 6;
  std::vector<std::array<float, 3>> w;  // RGB in [0,255]
  for (int i = 0; i < ry; ++i) w.push_back({255.0f, 255.0f * i / ry, 0.0f});
  for (int i = 0; i < yg; ++i) w.push_back({255.0f - 255.0f * i / yg, 255.0f, 0.0f});
  for (int i = 0; i < gc; ++i) w.push_back({0.0f, 255.0f, 255.0f * i / gc});
  for (int i = 0; i < cb; ++i) w.push_back({0.0f, 255.0f - 255.0f * i / cb, 255.0f});
  for (int i = 0; i < bm; ++i) w.push_back({255.0f * i / bm, 0.0f, 255.0f});
  for (int i = 0; i < mr; ++i) w.push_back({255.0f, 0.0f, 255.0f - 255.0f * i / mr});
  return w;
}

}  // namespace

cv::Mat flowColourWheel(const Image& flow, float maxMagnitude) {
  require(!flow.empty() && flow.channels() == 2, ErrorCode::InvalidImage, "flow picture",
          "expected a 2-channel flow field");
  static const std::vector<std::array<float, 3>> wheel = makeWheel();
  const int ncols = static_cast<int>(wheel.size());
  float maxRad = maxMagnitude;
  if (!(maxRad > 0.0f)) {
    maxRad = 0.0f;
    for (int y = 0; y < flow.height(); ++y)
      for (int x = 0; x < flow.width(); ++x) {
        const float u = flow.at(x, y, 0), v = flow.at(x, y, 1);
        if (isKnownFlow(u, v)) maxRad = std::max(maxRad, std::hypot(u, v));
      }
    if (maxRad <= 0.0f) maxRad = 1.0f;
  }
  cv::Mat out(flow.height(), flow.width(), CV_8UC3, cv::Scalar(0, 0, 0));
  for (int y = 0; y < flow.height(); ++y) {
    for (int x = 0; x < flow.width(); ++x) {
      const float u = flow.at(x, y, 0), v = flow.at(x, y, 1);
      if (!isKnownFlow(u, v)) continue;
      const float fx = u / maxRad, fy = v / maxRad;
      const float rad = std::sqrt(fx * fx + fy * fy);
      const float a = std::atan2(-fy, -fx) / kPi;
      const float fk = (a + 1.0f) / 2.0f * static_cast<float>(ncols - 1);
      const int k0 = static_cast<int>(fk);
      const int k1 = (k0 + 1) % ncols;
      const float f = fk - static_cast<float>(k0);
      cv::Vec3b& px = out.at<cv::Vec3b>(y, x);
      for (int c = 0; c < 3; ++c) {
        const float col0 = wheel[k0][c] / 255.0f, col1 = wheel[k1][c] / 255.0f;
        float col = (1.0f - f) * col0 + f * col1;
        // Saturation grows with the magnitude; beyond maxMagnitude it dims.
        col = rad <= 1.0f ? 1.0f - rad * (1.0f - col) : col * 0.75f;
        px[2 - c] = static_cast<unsigned char>(std::lround(255.0f * col));  // RGB -> BGR
      }
    }
  }
  return out;
}

}  // namespace strand::io
