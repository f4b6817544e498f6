// Images and maps for the remap tests: a small (128x96) version of the test
// rig's cameras, a smooth test image, and maps that leave the image.
#pragma once

#include <cmath>
#include <random>

#include "stereo_device_fixtures.hpp"
#include "strand/geometry/rectify_maps.hpp"
#include "strand/geometry/stereo_rectify.hpp"
#include "strand/image.hpp"

namespace strand::test {

constexpr int kRemapW = 128, kRemapH = 96;

// The test rig scaled to 128x96 (K / 5), still rectified.
inline geometry::StereoRig smallRectifiedRig() {
  geometry::StereoRig rig = makeTestRig(false);
  for (geometry::Intrinsics* c : {&rig.left, &rig.right}) {
    c->K.topRows<2>() /= 5.0;
    c->width = kRemapW;
    c->height = kRemapH;
  }
  geometry::rectifyRig(rig);
  return rig;
}

// Smooth values in [0.05, 0.95] (bounded gradient, for comparisons with
// cv::remap's 1/32-pixel coordinates), optionally with texture noise.
inline Image remapTestImage(int channels, double noise = 0.0, unsigned seed = 1) {
  Image img(kRemapW, kRemapH, channels);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int y = 0; y < kRemapH; ++y) {
    for (int x = 0; x < kRemapW; ++x) {
      for (int c = 0; c < channels; ++c) {
        const double v = 0.5 + 0.25 * std::sin(0.11 * x + 0.05 * y + c) +
                         0.15 * std::cos(0.07 * y - 0.03 * x) + noise * u(rng);
        img.at(x, y, c) = static_cast<float>(std::clamp(v, 0.05, 0.95));
      }
    }
  }
  return img;
}

// A rotation + 1.3x zoom-out about the centre, so a band of destination
// pixels samples outside the source; some coordinates land exactly on
// integers and on the last column/row.
inline Image leavingMap() {
  Image m(kRemapW, kRemapH, 2);
  const double c = std::cos(0.2), s = std::sin(0.2), cx = 63.5, cy = 47.5;
  for (int y = 0; y < kRemapH; ++y) {
    for (int x = 0; x < kRemapW; ++x) {
      const double dx = (x - cx) * 1.3, dy = (y - cy) * 1.3;
      m.at(x, y, 0) = static_cast<float>(cx + c * dx - s * dy);
      m.at(x, y, 1) = static_cast<float>(cy + s * dx + c * dy);
    }
  }
  m.at(5, 5, 0) = 0.0f, m.at(5, 5, 1) = 0.0f;
  m.at(6, 5, 0) = kRemapW - 1.0f, m.at(6, 5, 1) = kRemapH - 1.0f;
  m.at(7, 5, 0) = kRemapW - 0.5f, m.at(7, 5, 1) = 10.25f;
  m.at(8, 5, 0) = -0.5f, m.at(8, 5, 1) = -0.75f;
  m.at(9, 5, 0) = 40.0f, m.at(9, 5, 1) = 30.0f;
  return m;
}

// Map coordinates rounded to cv::remap's 1/32-pixel grid.
inline Image quantized(Image map) {
  for (std::size_t i = 0; i < map.pixelCount() * 2; ++i) {
    map.data()[i] = std::round(map.data()[i] * 32.0f) / 32.0f;
  }
  return map;
}

}  // namespace strand::test
