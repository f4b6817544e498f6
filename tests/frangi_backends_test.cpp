// Cross-backend agreement (the ncnn pattern): every available backend runs
// the same inputs and must match the cpu reference.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "cpu/cpu_backend.hpp"
#include "strand/eval/backend_validation.hpp"
#include "strand/eval/tolerances.hpp"
#include "strand/segmentation.hpp"
#include "support/geometry.hpp"
#include "support/synthetic.hpp"
#include "support/test_support.hpp"

using namespace strand;
using namespace strand::test;

namespace {

Image testImage() {
  // Straight and crossing lines, a ring, texture noise: 128x96.
  std::vector<eval::LineSpec> lines{
      {40.2, 30.5, 0.3, 1.5, 0.35}, {80.0, 50.0, 1.9, 2.0, 0.3}, {64.0, 48.0, 2.6, 1.2, -0.25}};
  Image img = eval::renderLines(128, 96, lines, 0.4);
  Image ring = eval::renderCircle(128, 96, 70.0, 45.0, 25.0, 1.5, 0.2, 0.0);
  for (int y = 0; y < 96; ++y)
    for (int x = 0; x < 128; ++x) img.at(x, y) += ring.at(x, y);
  eval::addNoise(img, 0.02, 3);
  return img;
}

struct Case {
  const char* name;
  FrangiParams params;
  bool blur;
  BlurMode mode;
};

std::vector<Case> cases() {
  std::vector<Case> out;
  FrangiParams one;
  one.sigmas = {2.0f};
  out.push_back({"single_bright", one, false, BlurMode::Sign});
  FrangiParams multi;
  multi.sigmas = {1.0f, 1.5f, 2.25f, 3.0f, 4.0f};
  multi.polarity = Polarity::Dark;
  out.push_back({"multi_dark", multi, true, BlurMode::Sign});
  FrangiParams autoc;
  autoc.sigmas = {1.5f, 2.5f};
  autoc.cAuto = true;
  out.push_back({"auto_c_tensor", autoc, true, BlurMode::Tensor});
  return out;
}

// The tolerances and metrics of `strand validate` (strand/eval/tolerances.hpp).
void expectAgree(const SegmentationResult& ref, const SegmentationResult& got, BlurMode mode,
                 const std::string& what) {
  namespace tol = eval::tolerance;
  ASSERT_GT(maxAbs(ref.vesselness), 0.0f) << what;
  const eval::FrangiDifference d = eval::frangiDifference(ref, got);
  EXPECT_LE(d.vesselness, tol::kFrangiVesselness) << what;
  EXPECT_LE(d.directionDeg, tol::kFrangiDirectionDeg) << what;
  // Scale ties can flip on rounding; they must stay rare.
  EXPECT_LE(d.scaleMismatch, tol::kFrangiScaleMismatch) << what;
  std::printf("    %s: V %.2e, direction %.2e deg, scale %.2e\n", what.c_str(), d.vesselness, d.directionDeg,
              d.scaleMismatch);
  if (!ref.blurred.empty()) {
    ASSERT_GT(maxAbs(ref.blurred), 0.0f);
    // Sign-aware sums agree up to the sign of the whole vector.
    // The sign mode's rare test flips aside (see tolerances.hpp).
    const double blurred = mode == BlurMode::Sign
                               ? eval::blurDifference(ref.blurred, got.blurred, tol::kBlurSignOutlierFraction)
                               : eval::blurDifference(ref.blurred, got.blurred, 0.0);
    EXPECT_LE(blurred, mode == BlurMode::Sign ? tol::kBlurSign : tol::kBlurTensor) << what << " (blur)";
    std::printf("    %s: blurred %.2e\n", what.c_str(), blurred);
  }
}

}  // namespace

TEST(FrangiBackends, GpuBackendsMatchCpu) {
  const Image img = testImage();
  auto cpuBe = cpu::create();
  int compared = 0;
  for (BackendKind kind : availableBackends()) {
    if (kind == BackendKind::Cpu) continue;
    std::string why;
    auto be = makeBackend(kind, &why);
    ASSERT_TRUE(be) << why;
    for (const auto& c : cases()) {
      std::optional<BlurParams> blur;
      if (c.blur) blur = BlurParams{1.5f, c.mode};
      const auto ref = segment(*cpuBe, img, c.params, blur);
      const auto got = segment(*be, img, c.params, blur);
      expectAgree(ref, got, c.mode, std::string(toString(kind)) + "/" + c.name);
      for (const auto& t : got.timings) EXPECT_GE(t.ms, 0.0);
      ++compared;
    }
  }
  if (compared == 0) GTEST_SKIP() << "no GPU backend driver present (lavapipe/PoCL absent)";
}

TEST(FrangiBackends, OddSizesAndTinyImages) {
  // Sizes that are not multiples of the workgroup, and the smallest image a
  // kernel fits in.
  auto cpuBe = cpu::create();
  for (BackendKind kind : availableBackends()) {
    if (kind == BackendKind::Cpu) continue;
    std::string why;
    auto be = makeBackend(kind, &why);
    ASSERT_TRUE(be) << why;
    for (auto [w, h] : {std::pair{67, 33}, std::pair{9, 9}, std::pair{130, 17}}) {
      Image img = eval::renderLines(w, h, {{w / 2.0, h / 2.0, 0.8, 1.0, 0.4}}, 0.2);
      FrangiParams p;
      p.sigmas = {1.0f, 2.0f};
      if (2 * FrangiParams::radiusFor(2.0f) + 1 > std::min(w, h)) p.sigmas = {1.0f};
      const auto ref = segment(*cpuBe, img, p, BlurParams{1.0f, BlurMode::Sign});
      const auto got = segment(*be, img, p, BlurParams{1.0f, BlurMode::Sign});
      expectAgree(ref, got, BlurMode::Sign,
                  std::string(toString(kind)) + " " + std::to_string(w) + "x" + std::to_string(h));
    }
  }
}

namespace {

// Every pixel of the scale maps: the count of pixels whose index differs.
int scaleMismatches(const Image& a, const Image& b) {
  EXPECT_EQ(a.width(), b.width());
  EXPECT_EQ(a.height(), b.height());
  int n = 0;
  for (int y = 0; y < a.height(); ++y)
    for (int x = 0; x < a.width(); ++x) n += a.at(x, y) != b.at(x, y) ? 1 : 0;
  return n;
}

// max |d - d_cpu| of the direction field V' = v1 V over every pixel,
// relative to max V_cpu (V' is 0 where V is, so no pixel is left out).
double directionDifference(const SegmentationResult& ref, const SegmentationResult& got) {
  return static_cast<double>(maxAbsDiff(ref.direction, got.direction)) / maxAbs(ref.vesselness);
}

// The image mirrored about each of its edges, 3x3 copies: the middle copy's
// neighbours are the reflect border (dcba|abcd) of the original.
Image reflectTiled(const Image& a) {
  const int w = a.width(), h = a.height();
  Image b(3 * w, 3 * h, 1);
  const auto fold = [](int i, int n) { return i < n ? n - 1 - i : i < 2 * n ? i - n : 3 * n - 1 - i; };
  for (int y = 0; y < 3 * h; ++y)
    for (int x = 0; x < 3 * w; ++x) b.at(x, y) = a.at(fold(x, w), fold(y, h));
  return b;
}

}  // namespace

// Every output everywhere, the scale map included where V is 0 (there every
// scale ties at 0 and the index must still be the first one's).
TEST(FrangiBackends, EveryOutputMatchesCpuOnEveryPixel) {
  const Image img = testImage();
  auto cpuBe = cpu::create();
  for (BackendKind kind : availableBackends()) {
    if (kind == BackendKind::Cpu) continue;
    std::string why;
    auto be = makeBackend(kind, &why);
    ASSERT_TRUE(be) << why;
    for (const auto& c : cases()) {
      const auto ref = segment(*cpuBe, img, c.params);
      const auto got = segment(*be, img, c.params);
      const std::string what = std::string(toString(kind)) + "/" + c.name;
      const int mismatched = scaleMismatches(ref.scale, got.scale);
      const double dir = directionDifference(ref, got);
      std::printf("    %s: scale indices differing %d of %d, direction (every pixel) %.2e\n", what.c_str(),
                  mismatched, img.width() * img.height(), dir);
      EXPECT_LE(mismatched, eval::tolerance::kFrangiScaleMismatchPixels) << what;
      EXPECT_LE(dir, eval::tolerance::kFrangiVesselness) << what;
    }
  }
}

// Where several scales give the same V the first one wins. Exact ties: a
// black image (every Hessian is exactly 0, so V = 0 at every scale), and a
// dark line under bright polarity (V = 0 wherever the second eigenvalue has
// the wrong sign). Every pixel with V = 0 must keep index 0, on every backend.
TEST(FrangiBackends, TiesGoToTheFirstScale) {
  const Image black(33, 21, 1);
  const Image dark = eval::renderLines(33, 21, {{16.0, 10.0, 0.4, 1.5, -0.4}}, 0.6);
  FrangiParams p;
  p.sigmas = {1.0f, 1.5f, 2.0f};
  p.polarity = Polarity::Bright;
  for (BackendKind kind : availableBackends()) {
    std::string why;
    auto be = makeBackend(kind, &why);
    ASSERT_TRUE(be) << why;
    for (const Image* img : {&black, &dark}) {
      const auto r = segment(*be, *img, p);
      const int n = img->width() * img->height();
      int zeros = 0, notFirst = 0;
      for (int y = 0; y < img->height(); ++y)
        for (int x = 0; x < img->width(); ++x) {
          if (r.vesselness.at(x, y) != 0.0f) continue;
          ++zeros;
          notFirst += r.scale.at(x, y) != 0.0f ? 1 : 0;
        }
      const std::string what = std::string(toString(kind)) + (img == &black ? " black" : " dark line");
      // The inputs must make ties, or the check means nothing.
      if (img == &black)
        EXPECT_EQ(zeros, n) << what;
      else
        EXPECT_GE(zeros, n / 10) << what;
      EXPECT_EQ(notFirst, 0) << what;
    }
  }
}

// The Gaussian derivatives read a reflect border (dcba|abcd): the response
// of an image equals the middle of the response of its mirrored 3x3 tiling,
// every output, every pixel, bit for bit (same taps, same order).
TEST(FrangiBackends, ReflectBorderEqualsTheMirroredTiling) {
  std::vector<eval::LineSpec> lines{{3.0, 10.0, 0.3, 1.2, 0.4}, {20.0, 1.5, 1.7, 1.0, 0.35}};
  Image a = eval::renderLines(29, 19, lines, 0.3);
  eval::addNoise(a, 0.02, 5);
  const Image b = reflectTiled(a);
  FrangiParams p;
  p.sigmas = {1.0f, 2.0f};
  for (BackendKind kind : availableBackends()) {
    std::string why;
    auto be = makeBackend(kind, &why);
    ASSERT_TRUE(be) << why;
    const auto ra = segment(*be, a, p);
    const auto rb = segment(*be, b, p);
    ASSERT_GT(maxAbs(ra.vesselness), 0.0f);
    double dv = 0.0, dd = 0.0;
    int scales = 0;
    for (int y = 0; y < a.height(); ++y)
      for (int x = 0; x < a.width(); ++x) {
        const int xb = x + a.width(), yb = y + a.height();
        dv = std::max(dv, static_cast<double>(std::fabs(ra.vesselness.at(x, y) - rb.vesselness.at(xb, yb))));
        for (int c = 0; c < 2; ++c)
          dd = std::max(
              dd, static_cast<double>(std::fabs(ra.direction.at(x, y, c) - rb.direction.at(xb, yb, c))));
        scales += ra.scale.at(x, y) != rb.scale.at(xb, yb) ? 1 : 0;
      }
    const double vmax = maxAbs(ra.vesselness);
    std::printf("    %s: original vs middle of the tiling: V %.2e, direction %.2e, scales %d\n",
                toString(kind), dv / vmax, dd / vmax, scales);
    EXPECT_LE(dv / vmax, eval::tolerance::kFrangiTiling) << toString(kind);
    EXPECT_LE(dd / vmax, eval::tolerance::kFrangiTiling) << toString(kind);
    EXPECT_EQ(scales, 0) << toString(kind);
  }
}
