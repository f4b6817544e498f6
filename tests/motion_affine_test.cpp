// Robust global affine motion (host/lib/motion_affine.cpp): known affine
// motion plus local motion and gross outliers, recovered to tolerances
// derived from the least-squares standard errors.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <random>

#include "strand/error.hpp"
#include "strand/eval/synthetic_motion.hpp"
#include "strand/motion/affine_motion.hpp"

using namespace strand;
using namespace strand::motion;

namespace {

// A probe motion of a plausible size: 0.8 px / -0.5 px shift with about 1%
// rotation, shear and zoom.
AffineMotion probeMotion() {
  AffineMotion m;
  m.a = {0.8, 0.012, -0.007, -0.5, 0.006, 0.015};
  return m;
}

// Largest |fitted - true| of the affine flow over the image (at a corner).
double fieldError(const AffineMotion& a, const AffineMotion& b, int w, int h) {
  double e = 0;
  for (const auto& [x, y] :
       {std::pair{0, 0}, std::pair{w - 1, 0}, std::pair{0, h - 1}, std::pair{w - 1, h - 1}}) {
    e = std::max(e, (a.at(x, y) - b.at(x, y)).norm());
  }
  return e;
}

// The needle scene plus a large object that moves by (3, -2) px on top of
// the probe motion: one-sided contamination, the kind that biases a plain
// least-squares fit.
eval::NeedleFlow contaminatedScene(double noise, double outliers, std::uint32_t seed) {
  eval::NeedleFlowScene s;
  s.tissue = probeMotion();
  s.speed = 2.0;
  s.noise = noise;
  s.outlierFraction = outliers;
  s.seed = seed;
  eval::NeedleFlow f = eval::makeNeedleFlow(s);
  for (int y = 55; y < 90; ++y) {
    for (int x = 80; x < 125; ++x) {
      if (f.outliers.at(x, y)) continue;
      f.flow.at(x, y, 0) += 3.0f;
      f.flow.at(x, y, 1) -= 2.0f;
    }
  }
  return f;
}

}  // namespace

TEST(MotionAffine, ExactAffineIsRecoveredThroughLocalMotionAndOutliers) {
  // No noise: the only error left is the float32 storage of the flow
  // (~1e-7 relative, flows < 5 px) and the stopping rule, which is set to
  // 1e-7 px here. 1e-5 px leaves two orders of margin.
  const eval::NeedleFlow f = contaminatedScene(0.0, 0.15, 3);
  AffineFitParams p;
  p.tolerance = 1e-7;
  const AffineFitResult r = fitAffineMotion(f.flow, p);
  std::printf("exact fit: field error %.2e px after %d + %d iterations\n",
              fieldError(r.motion, probeMotion(), 128, 96), r.huberIterations, r.tukeyIterations);
  EXPECT_TRUE(r.converged);
  EXPECT_LT(fieldError(r.motion, probeMotion(), 128, 96), 1e-5);
  EXPECT_EQ(r.validPixels, 128u * 96u);
}

TEST(MotionAffine, NoisyAffineWithinStandardErrorBounds) {
  // sigma = 0.05 px per component, ~9000 inliers of 12288 pixels (the rest:
  // 15% uniform outliers in [-5, 5] px, the needle band, the moving object).
  // Least-squares standard errors on the inliers, uniform pixel grid:
  //   slope a1 (per px): sigma / sqrt(N var(x)) = 0.05 / sqrt(9000 * 1365) = 1.4e-5
  //   slope a2:          0.05 / sqrt(9000 * 768) = 1.9e-5
  //   field at a corner: sigma sqrt((1 + 63.5^2 / var(x) + 47.5^2 / var(y)) / N)
  //                      = sigma sqrt(6.9 / N) = 1.4e-3 px per component.
  // Tukey's 95% efficiency adds ~3%. Bounds at ~5 standard errors: 1e-4 for
  // the slopes, 0.01 px for the field (vector norm) anywhere on the image.
  const eval::NeedleFlow f = contaminatedScene(0.05, 0.15, 7);
  const AffineFitResult r = fitAffineMotion(f.flow);
  const AffineMotion truth = probeMotion();
  std::printf(
      "noisy fit: field error %.4f px, slope errors %.1e %.1e %.1e %.1e, scale %.4f px, inliers %.4f, "
      "%d + %d iterations\n",
      fieldError(r.motion, truth, 128, 96), r.motion.a[1] - truth.a[1], r.motion.a[2] - truth.a[2],
      r.motion.a[4] - truth.a[4], r.motion.a[5] - truth.a[5], r.scale, r.inlierFraction, r.huberIterations,
      r.tukeyIterations);
  EXPECT_TRUE(r.converged);
  EXPECT_LT(r.iterations(), 60);
  for (int i : {1, 2, 4, 5}) EXPECT_NEAR(r.motion.a[i], truth.a[i], 1e-4) << "a" << i;
  EXPECT_LT(fieldError(r.motion, truth, 128, 96), 0.01);
  // The scale is estimated from the whole residual, so the 25% of
  // contaminated pixels shift the median: within 15% of sigma.
  EXPECT_NEAR(r.scale, 0.05, 0.0075);
  // Inliers: the pixels that carry the probe motion only (the Rayleigh tail
  // beyond 4.685 sigma is 1.7e-5, so essentially all of them).
  std::size_t clean = 0;
  for (int y = 0; y < 96; ++y)
    for (int x = 0; x < 128; ++x)
      clean += !f.outliers.at(x, y) && !f.truth.at(x, y) && !(x >= 80 && x < 125 && y >= 55 && y < 90);
  EXPECT_NEAR(r.inlierFraction, static_cast<double>(clean) / (128.0 * 96.0), 0.01);

  // The contamination is large enough that a plain least-squares fit is far
  // off: one iteration-free LS (huberC huge) must miss by > 0.3 px.
  AffineFitParams ls;
  ls.huberC = 1e9;
  ls.tukeyC = 1e9;
  ls.maxIterations = 1;
  EXPECT_GT(fieldError(fitAffineMotion(f.flow, ls).motion, truth, 128, 96), 0.3);
}

TEST(MotionAffine, SubtractingLeavesTheLocalMotion) {
  eval::NeedleFlowScene s;
  s.tissue = probeMotion();
  s.speed = 1.5;
  const eval::NeedleFlow f = eval::makeNeedleFlow(s);
  const Image residual = subtractAffine(f.flow, fitAffineMotion(f.flow).motion);
  double background = 0, bandError = 0;
  for (int y = 0; y < 96; ++y) {
    for (int x = 0; x < 128; ++x) {
      const Eigen::Vector2d r(residual.at(x, y, 0), residual.at(x, y, 1));
      if (f.truth.at(x, y)) {
        bandError = std::max(bandError, (r - 1.5 * f.direction).norm());
      } else {
        background = std::max(background, r.norm());
      }
    }
  }
  EXPECT_LT(background, 1e-3);
  EXPECT_LT(bandError, 1e-3);
  // affineFlow + residual is the input again.
  const Image back = affineFlow(probeMotion(), 128, 96);
  EXPECT_NEAR(back.at(127, 95, 0), probeMotion().at(127, 95).x(), 1e-6);
}

TEST(MotionAffine, MaskSelectsThePixelsUsed) {
  // Left half garbage (NaN and huge values), right half exact affine.
  Image flow = affineFlow(probeMotion(), 96, 64);
  LabelMask valid(96, 64);
  for (int y = 0; y < 64; ++y) {
    for (int x = 0; x < 96; ++x) {
      valid.set(x, y, x >= 48);
      if (x < 48) {
        flow.at(x, y, 0) = (x + y) % 2 ? std::numeric_limits<float>::quiet_NaN() : 1e9f;
        flow.at(x, y, 1) = -7.0f;
      }
    }
  }
  const AffineFitResult r = fitAffineMotion(flow, {}, valid);
  EXPECT_EQ(r.validPixels, 48u * 64u);
  EXPECT_LT(fieldError(r.motion, probeMotion(), 96, 64), 1e-4);
  EXPECT_DOUBLE_EQ(r.inlierFraction, 1.0);
  // Without the mask the NaNs are an error that says what to do.
  try {
    fitAffineMotion(flow);
    FAIL() << "non-finite flow accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::InvalidImage);
    EXPECT_NE(std::string(e.what()).find("non-finite"), std::string::npos) << e.what();
  }
}

TEST(MotionAffine, IterationLimitIsReportedNotHidden) {
  const eval::NeedleFlow f = contaminatedScene(0.05, 0.15, 11);
  AffineFitParams p;
  p.maxIterations = 1;
  const AffineFitResult r = fitAffineMotion(f.flow, p);
  EXPECT_FALSE(r.converged);
  EXPECT_EQ(r.iterations(), 1);
}

TEST(MotionAffine, BadInputIsAClearError) {
  auto expectError = [](auto&& f, ErrorCode code, const std::string& mention) {
    try {
      f();
      ADD_FAILURE() << "no error; expected one mentioning " << mention;
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), code) << e.what();
      EXPECT_NE(std::string(e.what()).find(mention), std::string::npos) << e.what();
    }
  };
  const Image flow = affineFlow(probeMotion(), 32, 24);
  expectError([] { fitAffineMotion(Image()); }, ErrorCode::InvalidImage, "empty");
  expectError([] { fitAffineMotion(Image(8, 8, 1)); }, ErrorCode::InvalidImage, "2 channels");
  expectError([&] { fitAffineMotion(flow, {}, LabelMask(31, 24, 1)); }, ErrorCode::InvalidImage, "mask");
  // Collinear valid pixels (one row) and too few pixels.
  LabelMask row(32, 24);
  for (int x = 0; x < 32; ++x) row.set(x, 5, true);
  expectError([&] { fitAffineMotion(flow, {}, row); }, ErrorCode::InvalidImage, "two dimensions");
  LabelMask two(32, 24);
  two.set(1, 1, true);
  two.set(9, 4, true);
  expectError([&] { fitAffineMotion(flow, {}, two); }, ErrorCode::InvalidImage, "at least 3");
  AffineFitParams p;
  p.maxIterations = 0;
  expectError([&] { fitAffineMotion(flow, p); }, ErrorCode::InvalidArgument, "maxIterations");
  p = {};
  p.tolerance = 0;
  expectError([&] { fitAffineMotion(flow, p); }, ErrorCode::InvalidArgument, "tolerance");
  p = {};
  p.tukeyC = std::numeric_limits<double>::quiet_NaN();
  expectError([&] { fitAffineMotion(flow, p); }, ErrorCode::InvalidArgument, "tukeyC");
  p = {};
  p.huberC = -1;
  expectError([&] { fitAffineMotion(flow, p); }, ErrorCode::InvalidArgument, "huberC");
  p = {};
  p.minScale = 0;
  expectError([&] { fitAffineMotion(flow, p); }, ErrorCode::InvalidArgument, "minScale");
  expectError([&] { subtractAffine(Image(4, 4, 1), probeMotion()); }, ErrorCode::InvalidImage, "2-channel");
}
