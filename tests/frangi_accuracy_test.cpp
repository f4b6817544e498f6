// Accuracy of the Frangi stage against geometry we construct: direction on
// the centre line, sub-pixel peak position, winning scale, polarity. Runs on
// the cpu reference; frangi_backends_test checks the GPU backends match it.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "core/frangi_math.hpp"
#include "cpu/cpu_backend.hpp"
#include "strand/eval/frangi_accuracy.hpp"
#include "strand/segmentation.hpp"
#include "support/geometry.hpp"
#include "support/synthetic.hpp"

using namespace strand;
using namespace strand::test;

namespace {

constexpr int kW = 128, kH = 96;

SegmentationResult run(const Image& img, FrangiParams p) {
  auto be = cpu::create();
  return segment(*be, img, p);
}

}  // namespace

TEST(FrangiPixel, MatchesTheFormulaForAKnownHessian) {
  // H = R diag(l1, l2) R^T with the l1 eigenvector at angle phi.
  for (double phi : {0.0, 0.3, 1.2, 2.0, 3.0}) {
    const double l1 = 0.02, l2 = -0.3;
    const double c = std::cos(phi), s = std::sin(phi);
    const double hxx = l1 * c * c + l2 * s * s, hyy = l1 * s * s + l2 * c * c, hxy = (l1 - l2) * c * s;
    const float beta = 0.5f, cc = 0.2f;
    const RidgePixel p = frangiPixel(float(hxx), float(hxy), float(hyy), beta, cc, 1.0f);
    const double rb = l1 / l2, s2 = l1 * l1 + l2 * l2;
    const double v = std::exp(-rb * rb / (2 * beta * beta)) * (1 - std::exp(-s2 / (2 * cc * cc)));
    EXPECT_NEAR(p.v, v, 1e-6);
    EXPECT_NEAR(p.s, std::sqrt(s2), 1e-6);
    EXPECT_LT(eval::orientationErrorDeg(p.dirX, p.dirY, c, s), 1e-3);
    EXPECT_GE(p.dirX, 0.0f);
    // Wrong polarity: exactly zero.
    EXPECT_EQ(frangiPixel(float(hxx), float(hxy), float(hyy), beta, cc, -1.0f).v, 0.0f);
  }
}

TEST(FrangiAccuracy, StraightLinesDirectionOnCentreLine) {
  auto be = cpu::create();
  for (double w : {1.0, 2.0, 3.0}) {
    const eval::ErrorStats s = eval::straightLineDirection(*be, w);
    ASSERT_GT(s.pixels, 24 * 2 * 20) << "w=" << w;
    EXPECT_LE(s.maxDeg, 0.5) << "w=" << w;
  }
}

TEST(FrangiAccuracy, ResponsePeaksOnTheTrueCentre) {
  auto be = cpu::create();
  for (double w : {1.5, 2.5}) EXPECT_LE(eval::peakOffset(*be, w), 0.1) << "w=" << w;
}

TEST(FrangiAccuracy, WinningScaleFollowsWidth) {
  // A Gaussian profile of width w under sigma^2-normalised second
  // derivatives responds most at sigma = sqrt(2) w; sigmas step by 0.25.
  auto be = cpu::create();
  for (double w : {1.0, 1.5, 2.0, 3.0})
    EXPECT_NEAR(eval::winningSigma(*be, w), std::sqrt(2.0) * w, 0.26) << w;
}

TEST(FrangiAccuracy, CircleDirectionIsTangent) {
  auto be = cpu::create();
  const eval::ErrorStats s = eval::circleDirection(*be, 30.0);
  ASSERT_GT(s.pixels, 100);
  EXPECT_LE(s.maxDeg, 0.5);
}

TEST(FrangiAccuracy, CrossingLinesKeepTheirDirectionsAwayFromTheCrossing) {
  auto be = cpu::create();
  for (double a : {70.0, 90.0}) {
    const eval::ErrorStats s = eval::crossingDirection(*be, a);
    ASSERT_GT(s.pixels, 10);
    EXPECT_LE(s.maxDeg, 0.5) << a;
  }
}

TEST(FrangiAccuracy, NoisyLinesStayWithinBounds) {
  // Noise 0.03 on a 0.4 line (SNR ~13): the centre-line direction stays
  // within a degree or two; the bounds are about twice the measured errors
  // (docs/segmentation.md).
  auto be = cpu::create();
  const eval::ErrorStats s = eval::noisyLineDirection(*be, 0.03);
  ASSERT_GT(s.pixels, 20);
  EXPECT_LE(s.medianDeg, 1.0);
  EXPECT_LE(s.p95Deg, 2.5);
}

TEST(FrangiAccuracy, ReportCoversEveryCheck) {
  auto be = cpu::create();
  const auto rows = eval::frangiAccuracyReport(*be);
  EXPECT_GE(rows.size(), 14u);
  for (const auto& r : rows) {
    if (r.bound <= 0) continue;
    if (r.metric == "winning sigma") continue;  // checked against sqrt(2) w above
    EXPECT_LE(r.value, r.bound) << r.test << " " << r.setting;
  }
}

TEST(FrangiAccuracy, PolaritySelectsBrightOrDark) {
  eval::LineSpec bright{64.0, 48.0, 1.0, 2.0, 0.4};
  eval::LineSpec dark{64.0, 48.0, 1.0, 2.0, -0.4};
  FrangiParams p;
  p.sigmas = {2.83f};
  p.c = 0.1f;  // S is ~0.1 here: V near the top of its range
  p.polarity = Polarity::Bright;
  EXPECT_GT(run(eval::renderLines(kW, kH, {bright}, 0.3), p).vesselness.at(64, 48), 0.1f);
  EXPECT_EQ(run(eval::renderLines(kW, kH, {dark}, 0.7), p).vesselness.at(64, 48), 0.0f);
  p.polarity = Polarity::Dark;
  EXPECT_GT(run(eval::renderLines(kW, kH, {dark}, 0.7), p).vesselness.at(64, 48), 0.1f);
  EXPECT_EQ(run(eval::renderLines(kW, kH, {bright}, 0.3), p).vesselness.at(64, 48), 0.0f);
}

TEST(FrangiAccuracy, AutoCIsHalfTheMaximumOfS) {
  // With c = max(S)/2 the structureness term at the strongest pixel is
  // 1 - exp(-2): the peak V of a straight line (R_B ~ 0) is close to it.
  eval::LineSpec l{64.0, 48.0, 0.4, 2.0, 0.4};
  FrangiParams p;
  p.sigmas = {2.83f};
  p.cAuto = true;
  const auto r = run(eval::renderLines(kW, kH, {l}, 0.3), p);
  float vmax = 0;
  for (int y = 20; y < kH - 20; ++y)
    for (int x = 20; x < kW - 20; ++x) vmax = std::max(vmax, r.vesselness.at(x, y));
  EXPECT_NEAR(vmax, 1.0 - std::exp(-2.0), 0.02);
}
