// FlowParams validation, the pyramid layout, and estimateFlow's bad-input
// errors: each names the problem (strand::Error with the right code).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numeric>

#include "cpu/cpu_backend.hpp"
#include "strand/error.hpp"
#include "strand/optical_flow.hpp"
#include "strand/pipeline.hpp"

using namespace strand;

namespace {

template <typename F>
void expectError(F&& f, ErrorCode code, const std::string& mention) {
  try {
    f();
    ADD_FAILURE() << "no error; expected one mentioning '" << mention << "'";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), code) << e.what();
    EXPECT_NE(std::string(e.what()).find(mention), std::string::npos) << e.what();
  }
}

void expectInvalid(FlowParams p, const std::string& mention) {
  expectError([&] { p.validate(); }, ErrorCode::InvalidArgument, mention);
  // The stage validates on construction too.
  expectError([&] { (void)makeOpticalFlowStage(p); }, ErrorCode::InvalidArgument, mention);
}

Image texture(int w, int h, float phase = 0.0f) {
  Image im(w, h, 1);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      im.at(x, y) =
          0.5f + 0.2f * std::sin(0.4f * x + phase) * std::cos(0.3f * y) + 0.1f * std::sin(0.9f * (x + y));
  return im;
}

}  // namespace

TEST(OpticalFlowParams, DefaultsAreValid) {
  FlowParams p;
  EXPECT_NO_THROW(p.validate());
  EXPECT_NO_THROW(p.validate(640, 480));
  EXPECT_FLOAT_EQ(p.epsilon, 0.001f);
  EXPECT_GT(p.eta, 0.0f);
  EXPECT_LT(p.eta, 1.0f);
}

TEST(OpticalFlowParams, ScaleFactorOutsideZeroOne) {
  for (float eta : {1.0f, 1.5f, 0.0f, -0.5f, std::numeric_limits<float>::quiet_NaN()}) {
    FlowParams p;
    p.eta = eta;
    expectInvalid(p, "eta");
  }
}

TEST(OpticalFlowParams, NegativeWeights) {
  FlowParams p;
  p.alpha = -0.1f;
  expectInvalid(p, "alpha");
  p.alpha = 0.0f;
  expectInvalid(p, "alpha");
  p = FlowParams{};
  p.gamma = -1.0f;
  expectInvalid(p, "gamma");
  p = FlowParams{};
  p.gamma = std::numeric_limits<float>::infinity();
  expectInvalid(p, "gamma");
  p = FlowParams{};
  p.epsilon = 0.0f;
  expectInvalid(p, "epsilon");
  p = FlowParams{};
  p.presmooth = -1.0f;
  expectInvalid(p, "presmooth");
}

TEST(OpticalFlowParams, ZeroIterations) {
  FlowParams p;
  p.outerIterations = 0;
  expectInvalid(p, "outer iterations");
  p = FlowParams{};
  p.innerIterations = 0;
  expectInvalid(p, "inner iterations");
  p = FlowParams{};
  p.sorIterations = 0;
  expectInvalid(p, "SOR iterations");
  p = FlowParams{};
  p.omega = 2.0f;
  expectInvalid(p, "omega");
  p.omega = 0.0f;
  expectInvalid(p, "omega");
  p = FlowParams{};
  p.levels = -1;
  expectInvalid(p, "levels");
  p = FlowParams{};
  p.minLevelSize = 3;
  expectInvalid(p, "min level size");
}

TEST(OpticalFlowParams, PyramidThatCannotBeBuilt) {
  FlowParams p;
  // The frame itself is below the minimum level size.
  expectError([&] { p.validate(6, 40); }, ErrorCode::InvalidArgument, "cannot build a pyramid");
  // More levels than fit.
  p.levels = 20;
  expectError([&] { p.validate(64, 48); }, ErrorCode::InvalidArgument, "cannot build a pyramid of 20 levels");
  // Through the pipeline and estimateFlow as well.
  auto be = cpu::create();
  expectError([&] { (void)estimateFlow(*be, texture(64, 48), texture(64, 48), p); },
              ErrorCode::InvalidArgument, "cannot build a pyramid");
  PipelineOptions opt;
  opt.inputs = {{"previous", 1}, {"image", 1}};
  Pipeline pipe(*be, 5, 5, opt);
  expectError([&] { pipe.add(makeOpticalFlowStage(FlowParams{})); }, ErrorCode::InvalidArgument,
              "cannot build a pyramid");
}

TEST(OpticalFlowParams, PyramidLevels) {
  FlowParams p;
  p.eta = 0.5f;
  p.minLevelSize = 8;
  const auto levels = flowPyramid(p, 100, 80);
  ASSERT_EQ(levels.size(), 4u);  // 100x80, 50x40, 25x20, 13x10; 6x5 is too small
  EXPECT_EQ(levels[0].width, 100);
  EXPECT_EQ(levels[0].height, 80);
  EXPECT_EQ(levels[3].width, 13);
  EXPECT_EQ(levels[3].height, 10);
  p.levels = 2;
  EXPECT_EQ(flowPyramid(p, 100, 80).size(), 2u);
  // eta close to 1: rounding repeats sizes, which are skipped.
  p.levels = 0;
  p.eta = 0.98f;
  const auto fine = flowPyramid(p, 20, 12);
  for (std::size_t k = 1; k < fine.size(); ++k) {
    EXPECT_TRUE(fine[k].width < fine[k - 1].width || fine[k].height < fine[k - 1].height);
    EXPECT_GE(std::min(fine[k].width, fine[k].height), 8);
  }
}

TEST(OpticalFlowParams, GaussianTaps) {
  const auto t = flowGaussianTaps(1.0f);
  ASSERT_EQ(t.size(), 7u);  // radius ceil(3 sigma)
  EXPECT_NEAR(std::accumulate(t.begin(), t.end(), 0.0), 1.0, 1e-6);
  for (std::size_t i = 0; i < t.size(); ++i) EXPECT_FLOAT_EQ(t[i], t[t.size() - 1 - i]);
  EXPECT_EQ(flowGaussianTaps(0.0f), std::vector<float>{1.0f});
  EXPECT_GT(flowAntiAliasSigma(0.5f), flowAntiAliasSigma(0.9f));
}

TEST(OpticalFlowParams, FramesOfDifferentSizes) {
  auto be = cpu::create();
  expectError([&] { (void)estimateFlow(*be, texture(64, 48), texture(64, 40), FlowParams{}); },
              ErrorCode::InvalidImage, "differ in size: 64x48 and 64x40");
}

TEST(OpticalFlowParams, EmptyOrNonFiniteFrames) {
  auto be = cpu::create();
  expectError([&] { (void)estimateFlow(*be, Image(), texture(64, 48), FlowParams{}); },
              ErrorCode::InvalidImage, "empty");
  Image nan = texture(64, 48);
  nan.at(10, 20) = std::numeric_limits<float>::quiet_NaN();
  expectError([&] { (void)estimateFlow(*be, texture(64, 48), nan, FlowParams{}); }, ErrorCode::InvalidImage,
              "non-finite value at pixel (10, 20)");
  Image inf = texture(64, 48);
  inf.at(3, 4) = std::numeric_limits<float>::infinity();
  expectError([&] { (void)estimateFlow(*be, inf, texture(64, 48), FlowParams{}); }, ErrorCode::InvalidImage,
              "frame 1");
  expectError([&] { (void)estimateFlow(*be, Image(64, 48, 2), texture(64, 48), FlowParams{}); },
              ErrorCode::InvalidImage, "channel");
}

TEST(OpticalFlowParams, IdenticalFramesGiveZeroFlow) {
  auto be = cpu::create();
  const Image f = estimateFlow(*be, texture(64, 48), texture(64, 48), FlowParams{});
  float worst = 0;
  for (std::size_t i = 0; i < 2 * f.pixelCount(); ++i) worst = std::max(worst, std::fabs(f.data()[i]));
  EXPECT_LT(worst, 1e-6f);
}
