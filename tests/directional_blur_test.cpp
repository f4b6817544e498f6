// Directional blur (Algorithm 1 and the tensor mode) on the cpu reference.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "cpu/directional_blur.hpp"
#include "strand/error.hpp"
#include "support/geometry.hpp"

using namespace strand;
using namespace strand::test;

namespace {

std::vector<float> field(int w, int h, float fx, float fy) {
  std::vector<float> f(static_cast<std::size_t>(w) * h * 2);
  for (std::size_t i = 0; i < f.size(); i += 2) {
    f[i] = fx;
    f[i + 1] = fy;
  }
  return f;
}

}  // namespace

TEST(DirectionalBlur, ConstantFieldIsUnchangedIncludingBorders) {
  const int w = 32, h = 24;
  auto src = field(w, h, 0.6f, -0.8f);
  std::vector<float> dst(src.size());
  for (BlurMode mode : {BlurMode::Sign, BlurMode::Tensor}) {
    cpu::directionalBlur(src.data(), dst.data(), w, h, {2.0f, mode});
    for (std::size_t i = 0; i < src.size(); i += 2) {
      // The tensor mode reports the orientation with x >= 0, like src here.
      EXPECT_NEAR(dst[i], src[i], 1e-5f);
      EXPECT_NEAR(dst[i + 1], src[i + 1], 1e-5f);
    }
  }
}

TEST(DirectionalBlur, SignFlipsDoNotCancel) {
  // The same orientation with random signs: a plain vector blur would cancel,
  // Algorithm 1 and the tensor mode keep the full magnitude.
  const int w = 40, h = 30;
  std::vector<float> src(static_cast<std::size_t>(w) * h * 2);
  std::mt19937 rng(5);
  const float ux = std::cos(0.6f), uy = std::sin(0.6f);
  for (std::size_t i = 0; i < src.size(); i += 2) {
    const float s = (rng() & 1u) ? 1.0f : -1.0f;
    src[i] = s * ux;
    src[i + 1] = s * uy;
  }
  std::vector<float> dst(src.size());
  for (BlurMode mode : {BlurMode::Sign, BlurMode::Tensor}) {
    cpu::directionalBlur(src.data(), dst.data(), w, h, {1.5f, mode});
    for (std::size_t i = 0; i < src.size(); i += 2) {
      EXPECT_NEAR(std::hypot(dst[i], dst[i + 1]), 1.0f, 1e-4f);
      EXPECT_LT(eval::orientationErrorDeg(dst[i], dst[i + 1], ux, uy), 0.01);
    }
  }
}

TEST(DirectionalBlur, SignModeFollowsAlgorithmOneOrder) {
  // 3x3 window by hand at the centre of a 5x5 field: two vectors, the
  // second perpendicular-ish and opposite, checks add/subtract decisions.
  const int w = 5, h = 5;
  std::vector<float> src(static_cast<std::size_t>(w) * h * 2, 0.0f);
  auto set = [&](int x, int y, float a, float b) {
    src[(static_cast<std::size_t>(y) * w + x) * 2] = a;
    src[(static_cast<std::size_t>(y) * w + x) * 2 + 1] = b;
  };
  set(2, 2, 1.0f, 0.0f);
  set(1, 1, -1.0f, 0.2f);  // first in raster order: opposite -> subtracted
  set(3, 3, 0.5f, 0.5f);
  const float sigma = 0.5f;  // radius 2: window covers the whole field
  std::vector<float> dst(src.size());
  cpu::directionalBlur(src.data(), dst.data(), w, h, {sigma, BlurMode::Sign});
  const auto win = makeBlurWindow(sigma);
  const int r = BlurParams::radiusFor(sigma), n = 2 * r + 1;
  auto G = [&](int l, int s) { return win[static_cast<std::size_t>(s + r) * n + (l + r)]; };
  float vx = G(0, 0) * 1.0f, vy = 0.0f;
  // (1,1) is offset (-1,-1): dot((vx,vy), (-1,0.2)) < 0 -> subtract.
  vx -= G(-1, -1) * -1.0f;
  vy -= G(-1, -1) * 0.2f;
  // (3,3) offset (1,1): dot > 0 -> add.
  vx += G(1, 1) * 0.5f;
  vy += G(1, 1) * 0.5f;
  EXPECT_NEAR(dst[(2 * w + 2) * 2], vx, 1e-7f);
  EXPECT_NEAR(dst[(2 * w + 2) * 2 + 1], vy, 1e-7f);
}

TEST(DirectionalBlur, WindowIsNormalised) {
  for (float s : {0.5f, 1.0f, 2.5f}) {
    const auto win = makeBlurWindow(s);
    double sum = 0;
    for (float v : win) sum += v;
    EXPECT_NEAR(sum, 1.0, 1e-6);
    const int n = 2 * BlurParams::radiusFor(s) + 1;
    EXPECT_EQ(win.size(), static_cast<std::size_t>(n * n));
  }
}

TEST(DirectionalBlur, BadParametersAreRejected) {
  EXPECT_THROW(BlurParams({0.0f, BlurMode::Sign}).validate(), Error);
  EXPECT_THROW(BlurParams({-1.0f, BlurMode::Sign}).validate(), Error);
  EXPECT_THROW(BlurParams({NAN, BlurMode::Sign}).validate(), Error);
  EXPECT_THROW(BlurParams({5.0f, BlurMode::Sign}).validate(20, 20), Error);
  EXPECT_NO_THROW(BlurParams({1.5f, BlurMode::Tensor}).validate(128, 96));
}
