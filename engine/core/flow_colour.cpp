#include "strand/flow_colour.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#include "strand/error.hpp"

namespace strand {
namespace {

constexpr float kPi = 3.14159265f;

// The benchmark's wheel: red-yellow-green-cyan-blue-magenta segments with
// 15, 6, 4, 11, 13 and 6 steps (chosen for perceptual uniformity).
std::vector<std::array<float, 3>> makeWheel() {
  const int ry = 15, yg = 6, gc = 4, cb = 11, bm = 13, mr = 6;
  std::vector<std::array<float, 3>> w;  // RGB in [0,1]
  for (int i = 0; i < ry; ++i) w.push_back({1.0f, 1.0f * i / ry, 0.0f});
  for (int i = 0; i < yg; ++i) w.push_back({1.0f - 1.0f * i / yg, 1.0f, 0.0f});
  for (int i = 0; i < gc; ++i) w.push_back({0.0f, 1.0f, 1.0f * i / gc});
  for (int i = 0; i < cb; ++i) w.push_back({0.0f, 1.0f - 1.0f * i / cb, 1.0f});
  for (int i = 0; i < bm; ++i) w.push_back({1.0f * i / bm, 0.0f, 1.0f});
  for (int i = 0; i < mr; ++i) w.push_back({1.0f, 0.0f, 1.0f - 1.0f * i / mr});
  return w;
}

float largestKnownMagnitude(const Image& flow) {
  float maxRad = 0.0f;
  for (int y = 0; y < flow.height(); ++y)
    for (int x = 0; x < flow.width(); ++x) {
      const float u = flow.at(x, y, 0), v = flow.at(x, y, 1);
      if (isKnownFlow(u, v)) maxRad = std::max(maxRad, std::hypot(u, v));
    }
  return maxRad > 0.0f && std::isfinite(maxRad) ? maxRad : 1.0f;
}

}  // namespace

bool isKnownFlow(float u, float v) {
  return std::isfinite(u) && std::isfinite(v) && std::fabs(u) <= 1e9f && std::fabs(v) <= 1e9f;
}

void drawFlowColourWheel(const Image& flow, float maxMagnitude, ColourOrder order, int pixelBytes,
                         std::uint8_t* dst, std::size_t strideBytes) {
  require(!flow.empty() && flow.channels() == 2, ErrorCode::InvalidImage, "flow picture",
          "expected a 2-channel flow field");
  require(pixelBytes == 3 || pixelBytes == 4, ErrorCode::InvalidArgument, "flow picture",
          "pixelBytes must be 3 or 4");
  require(dst != nullptr && strideBytes >= static_cast<std::size_t>(pixelBytes) * flow.width(),
          ErrorCode::InvalidArgument, "flow picture", "destination row too short");
  static const std::vector<std::array<float, 3>> wheel = makeWheel();
  const int ncols = static_cast<int>(wheel.size());
  const float maxRad = maxMagnitude > 0.0f ? maxMagnitude : largestKnownMagnitude(flow);
  for (int y = 0; y < flow.height(); ++y) {
    std::uint8_t* row = dst + static_cast<std::size_t>(y) * strideBytes;
    for (int x = 0; x < flow.width(); ++x) {
      std::uint8_t* px = row + static_cast<std::size_t>(pixelBytes) * x;
      px[0] = px[1] = px[2] = 0;
      if (pixelBytes == 4) px[3] = 255;
      const float u = flow.at(x, y, 0), v = flow.at(x, y, 1);
      if (!isKnownFlow(u, v)) continue;
      const float fx = u / maxRad, fy = v / maxRad;
      const float rad = std::sqrt(fx * fx + fy * fy);
      const float a = std::atan2(-fy, -fx) / kPi;
      const float fk = (a + 1.0f) / 2.0f * static_cast<float>(ncols - 1);
      const int k0 = std::clamp(static_cast<int>(fk), 0, ncols - 1);
      const int k1 = (k0 + 1) % ncols;
      const float f = fk - static_cast<float>(k0);
      for (int c = 0; c < 3; ++c) {
        float col = (1.0f - f) * wheel[k0][c] + f * wheel[k1][c];
        // Saturation grows with the magnitude; beyond maxMagnitude it dims.
        col = rad <= 1.0f ? 1.0f - rad * (1.0f - col) : col * 0.75f;
        px[order == ColourOrder::Bgr ? 2 - c : c] = static_cast<std::uint8_t>(std::lround(255.0f * col));
      }
    }
  }
}

}  // namespace strand
