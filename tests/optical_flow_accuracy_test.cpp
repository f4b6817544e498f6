// Accuracy of the Brox flow (cpu reference, default parameters) on frame
// pairs with known motion: a textured scene warped by translation,
// rotation, zoom, affine and smooth non-rigid fields, an object moving over
// a static background, and displacements of ~20 px that need the pyramid.
//
// The bounds: the frames are rendered at 4x resolution and box-filtered, so
// the truth holds to a few thousandths of a pixel; what remains is the
// solver's own error: bilinear warping biases sub-pixel shifts by ~0.01-0.02
// px (its phase error, zero at 0 and 0.5 px), and the smoothness term rounds
// fields with curvature (rotation, zoom, the non-rigid field). Each bound is
// about 2x the error measured when it was set (in the comment): a broken
// derivative, warp, prolongation or solver step gives 0.1-20 px, a rounding
// change does not move the error by 2x.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "cpu/cpu_backend.hpp"
#include "strand/eval/flow_eval.hpp"
#include "strand/eval/flow_eval_synthetic.hpp"
#include "strand/optical_flow.hpp"

using namespace strand;
using eval::SyntheticFlowPair;

namespace {

constexpr double kPi = 3.14159265358979323846;

double runEpe(const eval::SyntheticFlowPair& pair, const FlowParams& params = {}) {
  auto be = cpu::create();
  const Image flow = estimateFlow(*be, pair.frame1, pair.frame2, params);
  EXPECT_EQ(flow.channels(), 2);
  EXPECT_EQ(flow.width(), pair.frame1.width());
  EXPECT_EQ(flow.height(), pair.frame1.height());
  const double epe = eval::meanEndpointError(flow, pair);
  std::printf("    mean EPE %.4f px\n", epe);
  return epe;
}

// Affine motion about the frame centre: x' = c + A (x - c) + t.
eval::FlowMotion affine(double a, double b, double c, double d, double tx, double ty, int w, int h) {
  const double cx = (w - 1) / 2.0, cy = (h - 1) / 2.0;
  return [=](double x, double y, double* ox, double* oy) {
    *ox = cx + a * (x - cx) + b * (y - cy) + tx;
    *oy = cy + c * (x - cx) + d * (y - cy) + ty;
  };
}

eval::FlowMotion rotation(double degrees, int w, int h) {
  const double t = degrees * kPi / 180.0;
  return affine(std::cos(t), -std::sin(t), std::sin(t), std::cos(t), 0, 0, w, h);
}

}  // namespace

TEST(OpticalFlowAccuracy, SubPixelTranslation) {
  const auto pair = eval::makeWarpedPair(128, 96, affine(1, 0, 0, 1, 0.4, -0.3, 128, 96), 3);
  EXPECT_LT(runEpe(pair), 0.035);  // measured 0.017
}

TEST(OpticalFlowAccuracy, Translation) {
  const auto pair = eval::makeWarpedPair(128, 96, affine(1, 0, 0, 1, 2.6, -1.3, 128, 96), 3);
  EXPECT_LT(runEpe(pair), 0.04);  // measured 0.019
}

TEST(OpticalFlowAccuracy, Rotation) {
  const auto pair = eval::makeWarpedPair(128, 96, rotation(4.0, 128, 96), 4);
  EXPECT_LT(runEpe(pair), 0.14);  // measured 0.071
}

TEST(OpticalFlowAccuracy, Zoom) {
  const auto pair = eval::makeWarpedPair(128, 96, affine(1.05, 0, 0, 1.05, 0, 0, 128, 96), 5);
  EXPECT_LT(runEpe(pair), 0.08);  // measured 0.041
}

TEST(OpticalFlowAccuracy, Affine) {
  const auto pair = eval::makeWarpedPair(128, 96, affine(1.03, 0.02, -0.03, 0.98, 1.5, 0.7, 128, 96), 6);
  EXPECT_LT(runEpe(pair), 0.07);  // measured 0.035
}

TEST(OpticalFlowAccuracy, SmoothNonRigid) {
  const int w = 128, h = 96;
  const auto motion = [=](double x, double y, double* ox, double* oy) {
    *ox = x + 2.0 * std::sin(2 * kPi * y / h) + 0.8 * std::cos(2 * kPi * x / w);
    *oy = y + 1.5 * std::cos(2 * kPi * x / w) * std::sin(kPi * y / h);
  };
  const auto pair = eval::makeWarpedPair(w, h, motion, 7);
  EXPECT_LT(runEpe(pair), 0.13);  // measured 0.066
}

TEST(OpticalFlowAccuracy, ObjectOverStaticBackground) {
  const auto pair = eval::makeObjectPair(128, 96, 60, 45, 28, 20, 3.2, 1.7, 8);
  auto be = cpu::create();
  const Image flow = estimateFlow(*be, pair.frame1, pair.frame2, FlowParams{});
  // The object and the background separately: the background alone is easy.
  std::vector<std::uint8_t> object(pair.valid.size()), background(pair.valid.size());
  for (std::size_t i = 0; i < pair.valid.size(); ++i) {
    const bool moving = pair.truth.data()[2 * i] != 0.0f;
    object[i] = pair.valid[i] && moving;
    background[i] = pair.valid[i] && !moving;
  }
  const auto obj = eval::flowErrors(flow, pair.truth, object);
  const auto bg = eval::flowErrors(flow, pair.truth, background);
  std::printf("    object EPE %.4f px (%ld px), background EPE %.4f px (%ld px)\n", obj.epe, obj.pixels,
              bg.epe, bg.pixels);
  ASSERT_GT(obj.pixels, 1000);
  ASSERT_GT(bg.pixels, 4000);
  EXPECT_LT(obj.epe, 0.06);  // measured 0.026
  EXPECT_LT(bg.epe, 0.01);   // measured 0.0011
}

TEST(OpticalFlowAccuracy, LargeDisplacementNeedsThePyramid) {
  const int w = 160, h = 120;
  const auto pair = eval::makeWarpedPair(w, h, affine(1, 0, 0, 1, 16.5, -12.4, w, h), 9);
  EXPECT_LT(runEpe(pair), 0.03);  // measured 0.0035
  // A single level cannot reach it: the linearisation only holds for about
  // a pixel (and a few warps extend that to a few pixels).
  FlowParams flat;
  flat.levels = 1;
  EXPECT_GT(runEpe(pair, flat), 5.0);
}

TEST(OpticalFlowAccuracy, LargeRotationAndZoom) {
  const int w = 160, h = 120;
  const double t = 6.0 * kPi / 180.0, s = 1.12;
  const auto pair = eval::makeWarpedPair(
      w, h, affine(s * std::cos(t), -s * std::sin(t), s * std::sin(t), s * std::cos(t), 4.0, 2.0, w, h), 10);
  EXPECT_LT(runEpe(pair), 0.25);  // measured 0.128
}
