// Cross-backend agreement (the ncnn pattern): every available backend runs
// the same inputs and must match the cpu reference.
#include <gtest/gtest.h>

#include <cmath>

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
