// The remap stage on every backend: agreement with the cpu reference for
// each map layout, border rule and channel count; exact values where
// bilinear interpolation is exact; bad input.
#include <gtest/gtest.h>

#include "cpu/remap.hpp"
#include "remap_fixtures.hpp"
#include "strand/error.hpp"
#include "strand/eval/tolerances.hpp"
#include "strand/remap.hpp"
#include "support/test_support.hpp"

using namespace strand;
using namespace strand::test;

namespace {

std::map<std::string, Image> remapInputs(const Image& src, const Image& map, RemapMapLayout layout) {
  if (layout == RemapMapLayout::Interleaved) return {{"image", src}, {"map", map}};
  auto [mx, my] = geometry::splitMap(map);
  return {{"image", src}, {"map_x", mx}, {"map_y", my}};
}

Image runRemap(Backend& backend, const Image& src, const Image& map, const RemapParams& p) {
  return runStage(backend, makeRemapStage(p), remapInputs(src, map, p.layout), {"remapped"}).at("remapped");
}

}  // namespace

TEST(RemapBackends, AgreeWithCpuForEveryLayoutBorderAndChannelCount) {
  const geometry::StereoRig rig = smallRectifiedRig();
  const Image rect = geometry::rectificationMaps(rig).right;
  const Image leaving = leavingMap();
  std::map<std::string, Image> reference;
  for (BackendKind kind : availableBackends()) {
    std::string why;
    auto backend = makeBackend(kind, &why);
    ASSERT_TRUE(backend) << why;
    float worst = 0;
    for (RemapMapLayout layout : {RemapMapLayout::Interleaved, RemapMapLayout::Separate}) {
      for (RemapBorder border : {RemapBorder::Constant, RemapBorder::Replicate}) {
        for (int ch : {1, 3}) {
          for (int m = 0; m < 2; ++m) {
            RemapParams p;
            p.layout = layout;
            p.border = border;
            p.borderValue = 0.25f;
            p.channels = ch;
            const Image src = remapTestImage(ch, 0.05, 3 + ch);
            const Image out = runRemap(*backend, src, m == 0 ? rect : leaving, p);
            // The two layouts must give the same image, so they share a key.
            const std::string key =
                std::to_string(static_cast<int>(border)) + "/" + std::to_string(ch) + "/" + std::to_string(m);
            auto it = reference.find(key);
            if (it == reference.end()) {
              ASSERT_EQ(kind, BackendKind::Cpu);
              reference[key] = out;
              continue;
            }
            // The images are <= 1: max(1, max |r_cpu|) is 1.
            const float d = maxAbsDiff(out, it->second);
            worst = std::max(worst, d);
            EXPECT_LE(d, eval::tolerance::kRemap)
                << toString(kind) << " " << key << " layout " << static_cast<int>(layout);
          }
        }
      }
    }
    std::printf("[ info ] %s remap vs cpu: max |diff| %.2e\n", toString(kind), worst);
  }
}

TEST(RemapBackends, ExactWhereBilinearIsExact) {
  // A linear ramp is reproduced exactly by bilinear interpolation inside the
  // image; outside, constant gives borderValue and replicate the clamped ramp.
  Image ramp(kRemapW, kRemapH, 1);
  for (int y = 0; y < kRemapH; ++y)
    for (int x = 0; x < kRemapW; ++x) ramp.at(x, y) = 0.002f * x + 0.003f * y + 0.1f;
  Image map(kRemapW, kRemapH, 2);
  std::mt19937 rng(8);
  std::uniform_real_distribution<float> ux(0.0f, kRemapW - 1.0f), uy(0.0f, kRemapH - 1.0f);
  for (int y = 0; y < kRemapH; ++y) {
    for (int x = 0; x < kRemapW; ++x) {
      map.at(x, y, 0) = ux(rng);
      map.at(x, y, 1) = uy(rng);
    }
  }
  map.at(0, 0, 0) = -30.0f, map.at(0, 0, 1) = 20.5f;  // far left
  map.at(1, 0, 0) = 60.25f, map.at(1, 0, 1) = 1e6f;   // far below
  map.at(2, 0, 0) = -0.5f, map.at(2, 0, 1) = 10.0f;   // half a pixel out
  for (BackendKind kind : availableBackends()) {
    std::string why;
    auto backend = makeBackend(kind, &why);
    ASSERT_TRUE(backend) << why;
    for (RemapBorder border : {RemapBorder::Constant, RemapBorder::Replicate}) {
      RemapParams p;
      p.border = border;
      p.borderValue = 0.75f;
      const Image out = runRemap(*backend, ramp, map, p);
      float worst = 0;
      for (int y = 0; y < kRemapH; ++y) {
        for (int x = (y == 0 ? 3 : 0); x < kRemapW; ++x) {
          const float want = 0.002f * map.at(x, y, 0) + 0.003f * map.at(x, y, 1) + 0.1f;
          worst = std::max(worst, std::fabs(out.at(x, y) - want));
        }
      }
      EXPECT_LE(worst, 2e-6f) << toString(kind);
      if (border == RemapBorder::Constant) {
        EXPECT_EQ(out.at(0, 0), 0.75f) << toString(kind);
        EXPECT_EQ(out.at(1, 0), 0.75f) << toString(kind);
        // Half the taps are outside: the mean of the edge pixel and borderValue.
        EXPECT_NEAR(out.at(2, 0), 0.5f * (ramp.at(0, 10) + 0.75f), 1e-6f) << toString(kind);
      } else {
        EXPECT_NEAR(out.at(0, 0), 0.003f * 20.5f + 0.1f, 1e-6f) << toString(kind);
        EXPECT_NEAR(out.at(1, 0), 0.002f * 60.25f + 0.003f * (kRemapH - 1) + 0.1f, 1e-6f) << toString(kind);
        EXPECT_NEAR(out.at(2, 0), ramp.at(0, 10), 1e-6f) << toString(kind);
      }
    }
  }
}

TEST(RemapBackends, NonFiniteCoordinatesReadTheBorderValueInTheKernel) {
  // The pipeline rejects non-finite maps; the kernel itself stays defined.
  const Image src = remapTestImage(2);
  Image map(4, 1, 2, 10.0f);
  map.at(1, 0, 0) = std::nanf("");
  map.at(2, 0, 1) = INFINITY;
  map.at(3, 0, 0) = -INFINITY;
  Image dst(4, 1, 2);
  for (RemapBorder border : {RemapBorder::Constant, RemapBorder::Replicate}) {
    RemapParams p;
    p.border = border;
    p.channels = 2;
    p.borderValue = 0.5f;
    cpu::remap({src.data(), src.width(), src.height(), map.data(), map.data() + 1, 2, dst.data(), 4, 1}, p);
    EXPECT_EQ(dst.at(0, 0, 0), src.at(10, 10, 0));
    for (int x = 1; x < 4; ++x) {
      EXPECT_EQ(dst.at(x, 0, 0), 0.5f);
      EXPECT_EQ(dst.at(x, 0, 1), 0.5f);
    }
  }
}

TEST(RemapBackends, BadInputIsRejected) {
  RemapParams p;
  p.borderValue = std::nanf("");
  EXPECT_THROW(makeRemapStage(p), Error);
  p = RemapParams{};
  p.channels = 5;
  EXPECT_THROW(makeRemapStage(p), Error);
  p = RemapParams{};
  p.border = static_cast<RemapBorder>(7);
  EXPECT_THROW(makeRemapStage(p), Error);

  auto backend = makeBackend(BackendKind::Cpu, nullptr);
  const Image src = remapTestImage(1);
  Image map = leavingMap();
  RemapParams ok;
  // Non-finite map.
  map.at(3, 4, 1) = std::nanf("");
  try {
    runRemap(*backend, src, map, ok);
    FAIL() << "no error for a NaN map";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::InvalidImage);
    EXPECT_NE(std::string(e.what()).find("non-finite"), std::string::npos) << e.what();
  }
  // Map and image sizes differ.
  EXPECT_THROW(runRemap(*backend, src, Image(kRemapW, kRemapH - 1, 2), ok), Error);
  // A 1-channel map for the interleaved layout; a 2-channel image for a 1-channel stage.
  EXPECT_THROW(runStage(*backend, makeRemapStage(ok), {{"image", src}, {"map", Image(kRemapW, kRemapH, 1)}},
                        {"remapped"}),
               Error);
  EXPECT_THROW(runRemap(*backend, Image(kRemapW, kRemapH, 2), leavingMap(), ok), Error);
  // Separate layout with one map missing.
  ok.layout = RemapMapLayout::Separate;
  EXPECT_THROW(runStage(*backend, makeRemapStage(ok), {{"image", src}, {"map_x", Image(kRemapW, kRemapH, 1)}},
                        {"remapped"}),
               Error);

  // Map construction.
  geometry::StereoRig unrectified = makeTestRig(false);
  EXPECT_THROW(geometry::rectificationMaps(unrectified), Error);
  EXPECT_THROW(
      geometry::undistortRectifyMap(unrectified.left, Eigen::Matrix3d::Identity(), unrectified.left.K, 0, 10),
      Error);
  Eigen::Matrix3d singular = unrectified.left.K;
  singular(0, 0) = 0;
  EXPECT_THROW(geometry::undistortRectifyMap(unrectified.left, Eigen::Matrix3d::Identity(), singular, 64, 48),
               Error);
  EXPECT_THROW(geometry::undistortRectifyMap(unrectified.left, 2.0 * Eigen::Matrix3d::Identity(),
                                             unrectified.left.K, 64, 48),
               Error);
}
