// Tissue-motion segmentation (host/lib/motion_segmentation.cpp): the min cut
// is the exact minimum of Eq. 4.4 (brute force on tiny grids, a hand-solved
// chain, local optimality on a large grid), and on synthetic needle flows it
// finds the moving band through noise, global motion and outliers.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <random>

#include "strand/error.hpp"
#include "strand/eval/synthetic_motion.hpp"
#include "strand/motion/affine_motion.hpp"
#include "strand/motion/motion_segmentation.hpp"

using namespace strand;
using namespace strand::motion;

namespace {

AffineMotion probeMotion() {
  AffineMotion m;
  m.a = {0.8, 0.012, -0.007, -0.5, 0.006, 0.015};
  return m;
}

Image randomFlow(int w, int h, std::mt19937& rng, double range) {
  std::uniform_real_distribution<double> d(-range, range);
  Image f(w, h, 2);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      f.at(x, y, 0) = static_cast<float>(d(rng));
      f.at(x, y, 1) = static_cast<float>(d(rng));
    }
  return f;
}

LabelMask labelsFromBits(int w, int h, unsigned bits) {
  LabelMask m(w, h);
  for (int i = 0; i < w * h; ++i) m.set(i % w, i / w, (bits >> i) & 1u);
  return m;
}

// 4-connected dilation by one pixel.
LabelMask dilate4(const LabelMask& m) {
  LabelMask out(m.width(), m.height());
  for (int y = 0; y < m.height(); ++y)
    for (int x = 0; x < m.width(); ++x) {
      bool on = m.at(x, y);
      if (x > 0) on = on || m.at(x - 1, y);
      if (x + 1 < m.width()) on = on || m.at(x + 1, y);
      if (y > 0) on = on || m.at(x, y - 1);
      if (y + 1 < m.height()) on = on || m.at(x, y + 1);
      out.set(x, y, on);
    }
  return out;
}

// |a and not b|
std::size_t outside(const LabelMask& a, const LabelMask& b) {
  std::size_t n = 0;
  for (int y = 0; y < a.height(); ++y)
    for (int x = 0; x < a.width(); ++x) n += a.at(x, y) && !b.at(x, y);
  return n;
}

// The pipeline of Chen's section 4.1.3 from the flow on: robust affine
// removal, then the cut.
MotionSegmentation segmentScene(const eval::NeedleFlow& f, const MotionSegmentationParams& p,
                                const LabelMask& previous = {}) {
  const AffineFitResult a = fitAffineMotion(f.flow);
  return segmentMotion(subtractAffine(f.flow, a.motion), p, SegmentationInputs{previous, {}});
}

MotionSegmentationParams directed(const Eigen::Vector2d& d) {
  MotionSegmentationParams p;
  p.direction = d;
  return p;
}

}  // namespace

TEST(MotionSegmentation, HandSolvedChain) {
  // 3x1 image, undirected, k = 2: flows (2,0), (0.8,0), (0,0) give
  // xi_motion = 4, 1.6, 0 against xi_static = 1, and neighbour differences
  // 1.2 and 0.8 px.
  //   lambda = 1.5 (cuts cost 1.8, 1.2):
  //     111: -4 - 1.6 - 0           = -5.6   <- minimum
  //     110: -4 - 1.6 - 1 + 1.2     = -5.4
  //     100: -4 - 1 - 1 + 1.8       = -4.2
  //     000: -3
  //   lambda = 0.5 (cuts cost 0.6, 0.4):
  //     110: -6.6 + 0.4 = -6.2   <- minimum;  111: -5.6;  100: -6 + 0.6 = -5.4
  Image flow(3, 1, 2, 0.0f);
  flow.at(0, 0, 0) = 2.0f;
  flow.at(1, 0, 0) = 0.8f;
  MotionSegmentationParams p;
  MotionSegmentation s = segmentMotion(flow, p);
  EXPECT_TRUE(s.mask.at(0, 0) && s.mask.at(1, 0) && s.mask.at(2, 0));
  EXPECT_NEAR(s.energy, -5.6, 1e-6);
  p.lambda = 0.5;
  s = segmentMotion(flow, p);
  EXPECT_TRUE(s.mask.at(0, 0) && s.mask.at(1, 0) && !s.mask.at(2, 0));
  EXPECT_NEAR(s.energy, -6.2, 1e-6);
  EXPECT_EQ(s.movingPixels, 2u);
}

TEST(MotionSegmentation, MinCutEqualsBruteForceOnTinyGrids) {
  // Every labelling of 3x3 (512) and 4x3 (4096) grids, random flows up to
  // 1.5 px, random previous masks, both modes, several lambda: the cut's
  // energy is the minimum (up to double rounding).
  std::mt19937 rng(2024);
  int cases = 0;
  for (const auto& [w, h] : {std::pair{3, 3}, std::pair{4, 3}}) {
    for (int trial = 0; trial < (w * h == 9 ? 40 : 10); ++trial) {
      const Image flow = randomFlow(w, h, rng, 1.5);
      const LabelMask previous = trial % 2 ? labelsFromBits(w, h, static_cast<unsigned>(rng())) : LabelMask();
      for (double lambda : {0.0, 0.5, 1.5, 4.0}) {
        for (bool dir : {false, true}) {
          MotionSegmentationParams p;
          p.lambda = lambda;
          if (dir) p.direction = Eigen::Vector2d(0.6, -0.8);
          // Every third trial also has invalid pixels.
          const SegmentationInputs in{
              previous, trial % 3 == 2 ? labelsFromBits(w, h, static_cast<unsigned>(rng())) : LabelMask()};
          double best = std::numeric_limits<double>::infinity();
          for (unsigned bits = 0; bits < (1u << (w * h)); ++bits) {
            best = std::min(best, segmentationEnergy(flow, labelsFromBits(w, h, bits), p, in));
          }
          const MotionSegmentation s = segmentMotion(flow, p, in);
          EXPECT_NEAR(s.energy, best, 1e-9) << w << "x" << h << " trial " << trial << " lambda " << lambda;
          EXPECT_NEAR(segmentationEnergy(flow, s.mask, p, in), s.energy, 1e-12);
          ++cases;
        }
      }
    }
  }
  EXPECT_EQ(cases, (40 + 10) * 8);
}

TEST(MotionSegmentation, LargeGridIsLocallyOptimal) {
  // 160x120 smooth random flow: no single-pixel flip and no 2x2-block flip
  // lowers the energy of the cut (a necessary condition of the global
  // minimum that brute force cannot reach at this size).
  std::mt19937 rng(5);
  Image flow = randomFlow(160, 120, rng, 0.3);
  for (int y = 0; y < 120; ++y)
    for (int x = 0; x < 160; ++x)
      flow.at(x, y, 0) += static_cast<float>(1.2 * std::sin(x / 9.0) * std::cos(y / 7.0));
  const MotionSegmentationParams p;
  const MotionSegmentation s = segmentMotion(flow, p);
  ASSERT_GT(s.movingPixels, 1000u);
  ASSERT_LT(s.movingPixels, 160u * 120u - 1000u);
  // The energy change of a flip only involves the flipped pixels and their
  // neighbours, so it is the change of E on a window one pixel larger.
  auto windowEnergy = [&](const LabelMask& labels, int x0, int y0, int size) {
    const int xa = std::max(0, x0 - 1), ya = std::max(0, y0 - 1);
    const int xb = std::min(159, x0 + size), yb = std::min(119, y0 + size);
    Image f(xb - xa + 1, yb - ya + 1, 2);
    LabelMask l(xb - xa + 1, yb - ya + 1);
    for (int y = ya; y <= yb; ++y)
      for (int x = xa; x <= xb; ++x) {
        f.at(x - xa, y - ya, 0) = flow.at(x, y, 0);
        f.at(x - xa, y - ya, 1) = flow.at(x, y, 1);
        l.set(x - xa, y - ya, labels.at(x, y));
      }
    return segmentationEnergy(f, l, p);
  };
  LabelMask m = s.mask;
  int worse = 0, tried = 0;
  for (int y = 0; y + 1 < 120; ++y) {
    for (int x = 0; x + 1 < 160; ++x) {
      for (int size : {1, 2}) {
        const double before = windowEnergy(m, x, y, size);
        for (int dy = 0; dy < size; ++dy)
          for (int dx = 0; dx < size; ++dx) m.set(x + dx, y + dy, !m.at(x + dx, y + dy));
        worse += windowEnergy(m, x, y, size) < before - 1e-9;
        ++tried;
        for (int dy = 0; dy < size; ++dy)
          for (int dx = 0; dx < size; ++dx) m.set(x + dx, y + dy, !m.at(x + dx, y + dy));
      }
    }
  }
  EXPECT_EQ(tried, 2 * 159 * 119);
  EXPECT_EQ(worse, 0);
}

TEST(MotionSegmentation, ZeroLambdaIsThePerPixelTest) {
  // Without the neighbour term each pixel is moving exactly when
  // xi_motion > xi_static (ties go static: the smallest minimiser).
  std::mt19937 rng(9);
  const Image flow = randomFlow(64, 48, rng, 1.0);
  MotionSegmentationParams p;
  p.lambda = 0;
  p.direction = Eigen::Vector2d(1, 1);
  const MotionSegmentation s = segmentMotion(flow, p);
  for (int y = 0; y < 48; ++y)
    for (int x = 0; x < 64; ++x)
      ASSERT_EQ(s.mask.at(x, y), motionLikelihood(p, flow.at(x, y, 0), flow.at(x, y, 1), false) > 1.0)
          << x << "," << y;
}

TEST(MotionSegmentation, NeedleBandThroughNoiseAndGlobalMotion) {
  // A 6 px x 70 px band moving 1.5 px/frame along its axis (25 degrees)
  // inside tissue that moves affinely, noise 0.1 px per component.
  // What the energy predicts: inside the band xi_motion = 3 > 1; outside,
  // xi_motion = 2 |noise . d| exceeds 1 only beyond 5 sigma. At the band's
  // sharp edge a cut costs lambda * 1.5 = 2.25 per pixel pair, while moving
  // the boundary one pixel out costs 1 (a static pixel labelled moving) and
  // cuts between two static pixels (cost lambda |noise difference| ~ 0.2):
  // the optimum is the band dilated by one pixel (4-neighbour), and nothing
  // more, since a second ring gains nothing. So: the band is found whole,
  // the mask stays inside dilate4(band) up to a few noise pixels, and the
  // IoU with the band is about |band| / |dilate4(band)|.
  for (std::uint32_t seed : {1u, 2u, 3u}) {
    eval::NeedleFlowScene sc;
    sc.tissue = probeMotion();
    sc.noise = 0.1;
    sc.seed = seed;
    const eval::NeedleFlow f = eval::makeNeedleFlow(sc);
    const MotionSegmentation s = segmentScene(f, directed(f.direction));
    const LabelMask ring = dilate4(f.truth);
    const double predicted = static_cast<double>(f.truth.count()) / static_cast<double>(ring.count());
    const double iou = intersectionOverUnion(s.mask, f.truth);
    std::printf("seed %u: band %zu px, mask %zu px, IoU %.3f (predicted %.3f), IoU vs dilated band %.3f\n",
                seed, f.truth.count(), s.movingPixels, iou, predicted, intersectionOverUnion(s.mask, ring));
    // Missed band pixels can only be rasterisation corners: a corner pixel
    // with two static neighbours needs two ring pixels (cost 2) for its gain
    // of 3 - 1 = 2 minus noise.
    for (int y = 0; y < 96; ++y)
      for (int x = 0; x < 128; ++x)
        if (f.truth.at(x, y) && !s.mask.at(x, y)) {
          EXPECT_LE(f.truth.at(x - 1, y) + f.truth.at(x + 1, y) + f.truth.at(x, y - 1) + f.truth.at(x, y + 1),
                    2)
              << "missed band pixel " << x << "," << y << " is not a corner";
        }
    EXPECT_LE(outside(f.truth, s.mask), 3u) << "band pixels missed";
    EXPECT_LE(outside(s.mask, ring), 5u) << "moving pixels beyond the one-pixel ring";
    EXPECT_GE(iou, predicted - 0.03);
    EXPECT_GE(intersectionOverUnion(s.mask, ring), 0.95);
  }
}

TEST(MotionSegmentation, SmoothBand) {
  // The flow of a variational method has soft motion boundaries: the band's
  // local motion blurred by a 1.5 px Gaussian, noise 0.1 px. The motion
  // likelihood crosses xi_static where the blurred profile passes 1/3 of the
  // speed, ~0.7 px outside the band edge; the cut settles just outside,
  // where the flow flattens. Expected: the band plus about one pixel.
  eval::NeedleFlowScene sc;
  sc.tissue = probeMotion();
  sc.noise = 0.1;
  sc.edgeSoftness = 1.5;
  sc.seed = 4;
  const eval::NeedleFlow f = eval::makeNeedleFlow(sc);
  const MotionSegmentation s = segmentScene(f, directed(f.direction));
  const LabelMask ring2 = dilate4(dilate4(f.truth));
  const double iou = intersectionOverUnion(s.mask, f.truth);
  std::printf("soft band: band %zu px, mask %zu px, IoU %.3f, outside the 2-px dilation %zu px\n",
              f.truth.count(), s.movingPixels, iou, outside(s.mask, ring2));
  EXPECT_LE(outside(f.truth, s.mask), 3u);
  EXPECT_LE(outside(s.mask, ring2), 5u);
  // |band| / |1-px dilation| = 0.75; a few 2-px pixels lower it slightly.
  EXPECT_GE(iou, 0.72);
}

TEST(MotionSegmentation, IsolatedOutlierBecomesAPlus) {
  // What Eq. 4.4's neighbour cost does to a lone gross outlier, solved by
  // hand: flow (5, 0) at one pixel of a still 9x9 field, undirected, defaults.
  //   outlier alone moving:  gain 10 - 1 = 9, but its 4 cuts cost
  //                          4 * 1.5 * 5 = 30                 -> no
  //   outlier + its 4 neighbours moving: the neighbours cost 1 each (4), the
  //                          cuts lie between still pixels (0) -> E drops by
  //                          9 - 4 = 5                          -> yes
  // so the minimum is the 5-pixel plus. Real variational flow has no such
  // isolated outliers (its smoothness term removes them), but a noisy
  // block-matching flow would: docs/motion-segmentation.md.
  Image flow(9, 9, 2, 0.0f);
  flow.at(4, 4, 0) = 5.0f;
  const MotionSegmentation s = segmentMotion(flow, MotionSegmentationParams{});
  EXPECT_EQ(s.movingPixels, 5u);
  EXPECT_TRUE(s.mask.at(4, 4) && s.mask.at(3, 4) && s.mask.at(5, 4) && s.mask.at(4, 3) && s.mask.at(4, 5));
  EXPECT_NEAR(s.energy, -81.0 + 1.0 - 10.0 + 4.0, 1e-9);
}

TEST(MotionSegmentation, DirectedModeIgnoresMotionAcrossTheInsertion) {
  // Band A moves along the insertion direction d; blob B (a pulsing vessel,
  // say) moves perpendicular to d. Directed: only A. Undirected: both.
  eval::NeedleFlowScene sc;
  sc.tissue = probeMotion();
  sc.noise = 0.05;
  sc.entry = {10, 15};
  sc.angleDeg = 20;
  sc.length = 55;
  eval::NeedleFlow f = eval::makeNeedleFlow(sc);
  const Eigen::Vector2d perp(-f.direction.y(), f.direction.x());
  LabelMask blob(128, 96);
  for (int y = 0; y < 96; ++y)
    for (int x = 0; x < 128; ++x) {
      if (std::hypot(x - 100.0, y - 70.0) > 12) continue;
      blob.set(x, y, true);
      f.flow.at(x, y, 0) += static_cast<float>(1.5 * perp.x());
      f.flow.at(x, y, 1) += static_cast<float>(1.5 * perp.y());
    }
  const MotionSegmentation dirSeg = segmentScene(f, directed(f.direction));
  const MotionSegmentation undirSeg = segmentScene(f, MotionSegmentationParams{});
  const LabelMask notBlob = [&] {
    LabelMask m(128, 96, 1);
    for (int y = 0; y < 96; ++y)
      for (int x = 0; x < 128; ++x) m.set(x, y, !blob.at(x, y));
    return m;
  }();
  EXPECT_EQ(outside(f.truth, dirSeg.mask), 0u);
  EXPECT_EQ(outside(dirSeg.mask, notBlob), 0u) << "directed mode labelled the sideways blob";
  EXPECT_EQ(outside(f.truth, undirSeg.mask), 0u);
  EXPECT_EQ(outside(blob, undirSeg.mask), 0u) << "undirected mode missed the blob";
}

TEST(MotionSegmentation, TemporalPriorKeepsASlowNeedle) {
  // The band slows to 0.35 px/frame: xi_motion = 0.7 < 1, so on its own it
  // is static. With last frame's mask = the band, alpha = 3 makes it 2.1 > 1,
  // and cutting at its edge (lambda * 0.35 ~ 0.5 per pair) is cheaper than a
  // ring of static pixels (1 each): the mask is the band itself.
  eval::NeedleFlowScene sc;
  sc.tissue = probeMotion();
  sc.noise = 0.05;
  sc.speed = 0.35;
  const eval::NeedleFlow f = eval::makeNeedleFlow(sc);
  MotionSegmentationParams p = directed(f.direction);
  EXPECT_LT(segmentScene(f, p).movingPixels, 5u);
  const MotionSegmentation withPrior = segmentScene(f, p, f.truth);
  const double iou = intersectionOverUnion(withPrior.mask, f.truth);
  std::printf("slow band with prior: IoU %.3f\n", iou);
  EXPECT_GE(iou, 0.95);
  // alpha = 1 switches the prior off.
  p.alpha = 1.0;
  EXPECT_LT(segmentScene(f, p, f.truth).movingPixels, 5u);
  // The prior does not invent motion: last frame's mask over static tissue.
  eval::NeedleFlowScene still = sc;
  still.speed = 0;
  const eval::NeedleFlow g = eval::makeNeedleFlow(still);
  EXPECT_LT(segmentScene(g, directed(g.direction), g.truth).movingPixels, 5u);
}

TEST(MotionSegmentation, InvalidPixelsAreStaticAndInert) {
  // A strip of garbage flow (NaN and 10 px jumps) down the right border, as
  // a flow method leaves where the tissue leaves the field of view; the
  // band touches it. Marked invalid, the strip is static and the band's
  // segmentation is what it is without the strip.
  eval::NeedleFlowScene sc;
  sc.tissue = probeMotion();
  sc.entry = {60, 40};
  sc.angleDeg = 0;
  sc.length = 80;  // runs into the strip
  sc.noise = 0.05;
  eval::NeedleFlow f = eval::makeNeedleFlow(sc);
  const Image residual = subtractAffine(f.flow, probeMotion());
  Image garbage = residual;
  LabelMask valid(128, 96, 1);
  for (int y = 0; y < 96; ++y)
    for (int x = 122; x < 128; ++x) {
      valid.set(x, y, false);
      garbage.at(x, y, 0) = (x + y) % 3 ? 10.0f : std::numeric_limits<float>::quiet_NaN();
      garbage.at(x, y, 1) = (x * y) % 2 ? -10.0f : 4.0f;
    }
  const MotionSegmentationParams p = directed(f.direction);
  const MotionSegmentation s = segmentMotion(garbage, p, SegmentationInputs{{}, valid});
  const MotionSegmentation clean = segmentMotion(residual, p, SegmentationInputs{{}, valid});
  for (int y = 0; y < 96; ++y)
    for (int x = 0; x < 128; ++x) {
      ASSERT_EQ(s.mask.at(x, y), clean.mask.at(x, y)) << x << "," << y;
      if (x >= 122) {
        ASSERT_FALSE(s.mask.at(x, y));
      }
    }
  // The band is rows 37-43 from column 60 on: its 6 x 7 pixels in the strip
  // are static; of the rest, only the two entry corners may go (a corner's
  // gain, 3 - 1, ties with its two ring pixels, so noise decides).
  const std::size_t missed = outside(f.truth, s.mask);
  EXPECT_GE(missed, 42u);
  EXPECT_LE(missed, 44u);
  // flowTargetsInFrame: a pixel whose flow points out of the frame.
  Image out(8, 6, 2, 0.0f);
  out.at(7, 2, 0) = 0.5f;
  out.at(0, 0, 1) = -0.1f;
  out.at(3, 3, 0) = std::numeric_limits<float>::quiet_NaN();
  const LabelMask in = flowTargetsInFrame(out);
  EXPECT_EQ(in.count(), 8u * 6u - 3u);
  EXPECT_FALSE(in.at(7, 2) || in.at(0, 0) || in.at(3, 3));
}

TEST(MotionSegmentation, BadInputIsAClearError) {
  auto expectError = [](auto&& f, ErrorCode code, const std::string& mention) {
    try {
      f();
      ADD_FAILURE() << "no error; expected one mentioning " << mention;
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), code) << e.what();
      EXPECT_NE(std::string(e.what()).find(mention), std::string::npos) << e.what();
    }
  };
  const MotionSegmentationParams ok;
  Image flow(16, 12, 2, 0.0f);
  expectError([&] { segmentMotion(Image(), ok); }, ErrorCode::InvalidImage, "empty");
  expectError([&] { segmentMotion(Image(16, 12, 1), ok); }, ErrorCode::InvalidImage, "2 channels");
  expectError(
      [&] {
        segmentMotion(flow, ok, SegmentationInputs{LabelMask(12, 16), {}});
      },
      ErrorCode::InvalidImage, "previous mask");
  expectError(
      [&] {
        segmentMotion(flow, ok, SegmentationInputs{{}, LabelMask(16, 11)});
      },
      ErrorCode::InvalidImage, "valid-pixel mask");
  expectError([] { flowTargetsInFrame(Image(4, 4, 1)); }, ErrorCode::InvalidImage, "2-channel");
  expectError([&] { segmentationEnergy(flow, LabelMask(15, 12), ok); }, ErrorCode::InvalidImage,
              "differ in size");
  Image bad = flow;
  bad.at(3, 4, 1) = std::numeric_limits<float>::infinity();
  expectError([&] { segmentMotion(bad, ok); }, ErrorCode::InvalidImage, "non-finite flow at pixel (3, 4)");
  auto withParam = [&](auto set, const std::string& name) {
    MotionSegmentationParams p;
    set(p);
    expectError([&] { segmentMotion(flow, p); }, ErrorCode::InvalidArgument, name);
  };
  withParam([](auto& p) { p.lambda = -0.1; }, "lambda");
  withParam([](auto& p) { p.lambda = std::numeric_limits<double>::quiet_NaN(); }, "lambda");
  withParam([](auto& p) { p.k = 0; }, "MotionSegmentationParams.k");
  withParam([](auto& p) { p.alpha = 0; }, "alpha");
  withParam([](auto& p) { p.alpha = std::numeric_limits<double>::infinity(); }, "alpha");
  withParam([](auto& p) { p.staticLikelihood = -1; }, "staticLikelihood");
  withParam([](auto& p) { p.direction = Eigen::Vector2d(0, 0); }, "direction");
  withParam([](auto& p) { p.direction = Eigen::Vector2d(std::nan(""), 1); }, "direction");
}
