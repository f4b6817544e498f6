// Accuracy of the Frangi stage against geometry we construct: direction on
// the centre line, sub-pixel peak position, winning scale, polarity. Runs on
// the cpu reference; frangi_backends_test checks the GPU backends match it.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "core/frangi_math.hpp"
#include "cpu/cpu_backend.hpp"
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

struct CentreStats {
  int pixels = 0;
  double maxErr = 0, medianErr = 0, p95Err = 0;
};

// Direction errors on pixels within 0.5 px of the line, at least `margin`
// from the border.
CentreStats centreLineErrors(const SegmentationResult& r, const LineSpec& l, int margin,
                             double excludeX = -1e9, double excludeY = -1e9, double excludeR = 0) {
  std::vector<double> errs;
  const double tx = std::cos(l.angleRad), ty = std::sin(l.angleRad);
  for (int y = margin; y < kH - margin; ++y) {
    for (int x = margin; x < kW - margin; ++x) {
      const double d = -(x - l.cx) * ty + (y - l.cy) * tx;
      if (std::fabs(d) > 0.5) continue;
      if (std::hypot(x - excludeX, y - excludeY) < excludeR) continue;
      errs.push_back(orientationErrorDeg(r.direction.at(x, y, 0), r.direction.at(x, y, 1), tx, ty));
    }
  }
  CentreStats s;
  s.pixels = static_cast<int>(errs.size());
  if (errs.empty()) return s;
  std::sort(errs.begin(), errs.end());
  s.maxErr = errs.back();
  s.medianErr = errs[errs.size() / 2];
  s.p95Err = errs[static_cast<std::size_t>(0.95 * static_cast<double>(errs.size() - 1))];
  return s;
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
    EXPECT_LT(orientationErrorDeg(p.dirX, p.dirY, c, s), 1e-3);
    EXPECT_GE(p.dirX, 0.0f);
    // Wrong polarity: exactly zero.
    EXPECT_EQ(frangiPixel(float(hxx), float(hxy), float(hyy), beta, cc, -1.0f).v, 0.0f);
  }
}

TEST(FrangiAccuracy, StraightLinesDirectionOnCentreLine) {
  for (double w : {1.0, 2.0, 3.0}) {
    for (int a = 0; a < 24; ++a) {
      for (double amp : {0.4, -0.4}) {
        LineSpec l{64.3, 48.2, a * 7.5 * kPi / 180.0, w, amp};
        FrangiParams p;
        p.sigmas = {static_cast<float>(std::sqrt(2.0) * w)};
        p.polarity = amp > 0 ? Polarity::Bright : Polarity::Dark;
        const auto r = run(renderLines(kW, kH, {l}, 0.5), p);
        const CentreStats s = centreLineErrors(r, l, FrangiParams::radiusFor(p.sigmas[0]) + 1);
        ASSERT_GT(s.pixels, 20);
        EXPECT_LE(s.maxErr, 0.5) << "w=" << w << " angle=" << a * 7.5 << " amp=" << amp;
      }
    }
  }
}

TEST(FrangiAccuracy, ResponsePeaksOnTheTrueCentre) {
  // Cross-sections along rows (steep lines) or columns (flat lines), with a
  // parabola through the three samples around the maximum.
  double worst = 0;
  for (double w : {1.5, 2.5}) {
    for (int a = 0; a < 12; ++a) {
      const double ang = (a * 15.0 + 3.0) * kPi / 180.0;
      LineSpec l{63.37, 47.71, ang, w, 0.4};
      FrangiParams p;
      p.sigmas = {static_cast<float>(std::sqrt(2.0) * w)};
      const auto r = run(renderLines(kW, kH, {l}, 0.3), p);
      const int margin = FrangiParams::radiusFor(p.sigmas[0]) + 4;
      const bool steep = std::fabs(std::sin(ang)) > std::fabs(std::cos(ang));
      const double tx = std::cos(ang), ty = std::sin(ang);
      const int n = steep ? kH : kW;
      for (int t = margin; t < n - margin; ++t) {
        // True crossing of this row/column with the line.
        const double cross = steep ? l.cx + (t - l.cy) * tx / ty : l.cy + (t - l.cx) * ty / tx;
        const int ci = static_cast<int>(std::lround(cross));
        if (ci < margin || ci >= (steep ? kW : kH) - margin) continue;
        auto V = [&](int u) { return steep ? r.vesselness.at(u, t) : r.vesselness.at(t, u); };
        int best = ci;
        for (int u = ci - 2; u <= ci + 2; ++u) {
          if (V(u) > V(best)) best = u;
        }
        const double ym = V(best - 1), y0 = V(best), yp = V(best + 1);
        const double off = 0.5 * (ym - yp) / (ym - 2 * y0 + yp);
        // Along-row error times |sin| (or |cos|) is the normal distance.
        const double err = std::fabs(best + off - cross) * (steep ? std::fabs(ty) : std::fabs(tx));
        worst = std::max(worst, err);
      }
    }
  }
  EXPECT_LE(worst, 0.1);
  RecordProperty("worst_peak_offset_px", std::to_string(worst));
}

TEST(FrangiAccuracy, WinningScaleFollowsWidth) {
  // A Gaussian profile of width w under sigma^2-normalised second
  // derivatives responds most at sigma = sqrt(2) w.
  std::vector<float> sigmas;
  for (float s = 1.0f; s <= 6.01f; s += 0.25f) sigmas.push_back(s);
  for (double w : {1.0, 1.5, 2.0, 3.0}) {
    LineSpec l{64.0, 48.0, 0.5, w, 0.4};
    FrangiParams p;
    p.sigmas = sigmas;
    const auto r = run(renderLines(kW, kH, {l}, 0.3), p);
    const float win = sigmas[static_cast<std::size_t>(r.scale.at(64, 48))];
    EXPECT_NEAR(win, std::sqrt(2.0) * w, 0.26) << "w=" << w;
  }
}

TEST(FrangiAccuracy, CircleDirectionIsTangent) {
  const double cx = 64.2, cy = 47.9, rad = 30.0;
  FrangiParams p;
  p.sigmas = {2.5f};
  const auto r = run(renderCircle(kW, kH, cx, cy, rad, 1.8, 0.4, 0.3), p);
  double worst = 0;
  int n = 0;
  for (int y = 0; y < kH; ++y) {
    for (int x = 0; x < kW; ++x) {
      const double d = std::hypot(x - cx, y - cy);
      if (std::fabs(d - rad) > 0.5) continue;
      const double tx = -(y - cy) / d, ty = (x - cx) / d;
      worst = std::max(worst, orientationErrorDeg(r.direction.at(x, y, 0), r.direction.at(x, y, 1), tx, ty));
      ++n;
    }
  }
  ASSERT_GT(n, 100);
  EXPECT_LE(worst, 0.5);
}

TEST(FrangiAccuracy, CrossingLinesKeepTheirDirectionsAwayFromTheCrossing) {
  LineSpec a{64.0, 48.0, 30.0 * kPi / 180.0, 1.5, 0.4};
  LineSpec b{64.0, 48.0, 100.0 * kPi / 180.0, 1.5, 0.4};
  FrangiParams p;
  p.sigmas = {2.1f};
  const auto r = run(renderLines(kW, kH, {a, b}, 0.3), p);
  const int margin = FrangiParams::radiusFor(2.1f) + 1;
  // Outside 6 sigma of the crossing the other line no longer reaches.
  for (const auto& l : {a, b}) {
    const CentreStats s = centreLineErrors(r, l, margin, 64.0, 48.0, 6 * 2.1 + 3 * 1.5);
    ASSERT_GT(s.pixels, 10);
    EXPECT_LE(s.maxErr, 0.5);
  }
  // At the crossing the response is still there (no hole).
  EXPECT_GT(r.vesselness.at(64, 48), 0.0f);
}

TEST(FrangiAccuracy, NoisyLinesStayWithinBounds) {
  // Noise 0.03 on a 0.4 line (SNR ~13): the centre-line direction stays
  // within a few degrees; the bounds are about twice the errors measured.
  LineSpec l{64.3, 48.2, 0.7, 2.0, 0.4};
  FrangiParams p;
  p.sigmas = {2.83f};
  Image img = renderLines(kW, kH, {l}, 0.3);
  addNoise(img, 0.03, 7);
  const auto r = run(img, p);
  const CentreStats s = centreLineErrors(r, l, FrangiParams::radiusFor(2.83f) + 1);
  ASSERT_GT(s.pixels, 20);
  EXPECT_LE(s.medianErr, 1.0);
  EXPECT_LE(s.p95Err, 2.5);
  RecordProperty("noisy_median_deg", std::to_string(s.medianErr));
  RecordProperty("noisy_p95_deg", std::to_string(s.p95Err));
}

TEST(FrangiAccuracy, PolaritySelectsBrightOrDark) {
  LineSpec bright{64.0, 48.0, 1.0, 2.0, 0.4};
  LineSpec dark{64.0, 48.0, 1.0, 2.0, -0.4};
  FrangiParams p;
  p.sigmas = {2.83f};
  p.c = 0.1f;  // S is ~0.1 here: V near the top of its range
  p.polarity = Polarity::Bright;
  EXPECT_GT(run(renderLines(kW, kH, {bright}, 0.3), p).vesselness.at(64, 48), 0.1f);
  EXPECT_EQ(run(renderLines(kW, kH, {dark}, 0.7), p).vesselness.at(64, 48), 0.0f);
  p.polarity = Polarity::Dark;
  EXPECT_GT(run(renderLines(kW, kH, {dark}, 0.7), p).vesselness.at(64, 48), 0.1f);
  EXPECT_EQ(run(renderLines(kW, kH, {bright}, 0.3), p).vesselness.at(64, 48), 0.0f);
}

TEST(FrangiAccuracy, AutoCIsHalfTheMaximumOfS) {
  // With c = max(S)/2 the structureness term at the strongest pixel is
  // 1 - exp(-2): the peak V of a straight line (R_B ~ 0) is close to it.
  LineSpec l{64.0, 48.0, 0.4, 2.0, 0.4};
  FrangiParams p;
  p.sigmas = {2.83f};
  p.cAuto = true;
  const auto r = run(renderLines(kW, kH, {l}, 0.3), p);
  float vmax = 0;
  for (int y = 20; y < kH - 20; ++y)
    for (int x = 20; x < kW - 20; ++x) vmax = std::max(vmax, r.vesselness.at(x, y));
  EXPECT_NEAR(vmax, 1.0 - std::exp(-2.0), 0.02);
}
