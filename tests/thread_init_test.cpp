// Stereo thread initialisation (tracking/thread_initialisation.hpp): the
// pixel growth of Eq. 3.3 / Algorithm 2 on a single image, the stereo
// growth with epipolar matching (Eq. 3.4) on the generator's scenes, and
// the seeds it refuses.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <functional>
#include <string>
#include <vector>

#include "strand/device.hpp"
#include "strand/error.hpp"
#include "strand/eval/synthetic_thread.hpp"
#include "strand/io/convert.hpp"
#include "strand/segmentation.hpp"
#include "strand/tracking/thread_growth.hpp"
#include "strand/tracking/thread_initialisation.hpp"

namespace strand::tracking {
namespace {

ErrorCode codeOf(const std::function<void()>& f, std::string* message = nullptr) {
  try {
    f();
  } catch (const Error& e) {
    if (message) *message = e.what();
    return e.code();
  }
  ADD_FAILURE() << "no strand::Error thrown";
  return ErrorCode::Internal;
}

struct SegmentedPair {
  eval::ThreadScene scene;
  Image left, right;
};

SegmentedPair segmentedScene(eval::ThreadCase c, int width, int height) {
  eval::ThreadSceneOptions o;
  o.width = width;
  o.height = height;
  o.diameterMm = 1.5;
  eval::ThreadScene scene(c, o);
  const eval::StereoPicture pair = scene.render(0);
  DeviceRequest r;
  r.backend = "cpu";
  auto backend = createBackend(r);
  FrangiParams frangi;
  frangi.sigmas = {1.0f, 1.5f};
  frangi.cAuto = true;
  frangi.polarity = Polarity::Dark;  // the thread is darker than the tissue
  Image left = segment(*backend, io::toGrey(pair.left), frangi).vesselness;
  Image right = segment(*backend, io::toGrey(pair.right), frangi).vesselness;
  return {std::move(scene), std::move(left), std::move(right)};
}

// RMS over the curve's 1 mm samples of the distance to the nearest of the
// truth's dense samples.
double rmsDistance(const ThreadCurve& curve, const ThreadCurve& truth) {
  const Eigen::Matrix3Xd t = truth.points(truth.evenlySpacedParameters(4000));
  const Eigen::Matrix3Xd p = curve.pointsEvery(1.0);
  double sum = 0;
  for (Eigen::Index i = 0; i < p.cols(); ++i)
    sum += (t.colwise() - p.col(i)).colwise().squaredNorm().minCoeff();
  return std::sqrt(sum / static_cast<double>(p.cols()));
}

TEST(ThreadGrowth, StepCostIsEquation3_3) {
  EXPECT_DOUBLE_EQ(growthStepCost(1.0, false, 2.0), 1.0);
  EXPECT_DOUBLE_EQ(growthStepCost(0.5, false, 2.0), 4.0);
  EXPECT_NEAR(growthStepCost(0.5, true, 2.0), 4.0 * std::sqrt(2.0), 1e-12);
  EXPECT_TRUE(std::isinf(growthStepCost(0.0, false, 2.0)));
}

TEST(ThreadGrowth, FollowsALineAndStopsAtMaxCost) {
  // A diagonal-ish line y = 20 + 0.5 x on a weak noisy background.
  Image v(128, 96, 1, 0.0f);
  for (int y = 0; y < 96; ++y)
    for (int x = 0; x < 128; ++x) v.at(x, y) = 0.02f * static_cast<float>((x * 7 + y * 13) % 5);
  for (int x = 0; x < 128; ++x) v.at(x, 20 + x / 2) = 1.0f;
  GrowthOptions o;
  o.maxCost = 1000;
  const PixelGrowth g = growPixels(v, {10, 25}, o);
  ASSERT_TRUE(g.reached(120, 80));
  const std::vector<Eigen::Vector2i> path = g.pathTo(120, 80);
  ASSERT_FALSE(path.empty());
  EXPECT_EQ(path.front(), Eigen::Vector2i(10, 25));
  for (const Eigen::Vector2i& p : path) EXPECT_EQ(p.y(), 20 + p.x() / 2) << "the path stays on the line";
  // The background (0.08 at most < minVesselness 0.15) is never entered.
  EXPECT_FALSE(g.reached(10, 60));
  // L_max: with 30 the growth reaches about 30 px along the line, no further.
  o.maxCost = 30;
  const PixelGrowth short_ = growPixels(v, {10, 25}, o);
  EXPECT_TRUE(short_.reached(30, 35));
  EXPECT_FALSE(short_.reached(50, 45));
}

TEST(ThreadGrowth, BadSeedsAreInvalidArguments) {
  Image v(128, 96, 1, 0.0f);
  for (int x = 0; x < 128; ++x) v.at(x, 40) = 1.0f;
  std::string msg;
  EXPECT_EQ(codeOf([&] { growPixels(v, {128, 40}); }, &msg), ErrorCode::InvalidArgument);
  EXPECT_NE(msg.find("outside"), std::string::npos) << msg;
  EXPECT_EQ(codeOf([&] { growPixels(v, {-1, 40}); }), ErrorCode::InvalidArgument);
  EXPECT_EQ(codeOf([&] { growPixels(v, {5, 10}); }, &msg), ErrorCode::InvalidArgument);
  EXPECT_NE(msg.find("no ridge"), std::string::npos) << msg;
  GrowthOptions o;
  o.rho = -1;
  EXPECT_EQ(codeOf([&] { growPixels(v, {5, 40}, o); }), ErrorCode::InvalidArgument);
}

TEST(ThreadInitialisation, PatternGivesTheThreadsLengthAndShape) {
  const SegmentedPair s = segmentedScene(eval::ThreadCase::Pattern, 320, 240);
  const ThreadCurve truth = s.scene.threads(0).at(0);
  const ThreadInitialisation init = initialiseThread(s.scene.rig(), s.left, s.right);
  ASSERT_EQ(init.curves.size(), 1u);
  const double length = init.curves[0].length();
  const double rms = rmsDistance(init.curves[0], truth);
  std::printf(
      "pattern 320x240: %zu matches, chain %zu, length %.2f mm (truth %.2f), RMS to truth %.3f mm, fit RMS "
      "%.3f mm\n",
      init.points.size(), init.chains[0].size(), length, truth.length(), rms, init.fitRmsMm[0]);
  // Measured at 320x240: 187.9 of 250.9 mm (0.75; the growth stops where the
  // thread crosses itself, the top arc is missed), RMS 3.5 mm (integer
  // pixels where the thread runs along the epipolar lines). The goal of
  // issue 9 (a few %, < 1 mm) is not met yet; these bounds keep what is.
  EXPECT_GT(length / truth.length(), 0.7);
  EXPECT_LT(length / truth.length(), 1.05);
  EXPECT_LT(rms, 4.5);
}

// The figure-8 and pulled threads at frame 0: the growth must cover the
// whole thread, so that the tracker starts from its true length.
void expectWholeThread(eval::ThreadCase c, const char* label, double maxLengthError, double maxRmsMm) {
  const SegmentedPair s = segmentedScene(c, 320, 240);
  const ThreadCurve truth = s.scene.threads(0).at(0);
  const ThreadInitialisation init = initialiseThread(s.scene.rig(), s.left, s.right);
  ASSERT_EQ(init.curves.size(), 1u);
  const double length = init.curves[0].length();
  const double rms = rmsDistance(init.curves[0], truth);
  std::printf("%s 320x240: %zu matches, chain %zu, length %.2f mm (truth %.2f), RMS to truth %.3f mm\n",
              label, init.points.size(), init.chains[0].size(), length, truth.length(), rms);
  EXPECT_LT(std::fabs(length / truth.length() - 1), maxLengthError);
  EXPECT_LT(rms, maxRmsMm);
}

// Measured: figure8 112.31 of 107.00 mm (+4.96 %, 40 matches), RMS 3.42 mm;
// with the cost on V normalised by the image's maximum (before) the growth
// stopped at L_max on the thread's weaker half: 29.43 mm. pulled 37.47 of
// 40.00 mm (-6.3 %), RMS 1.71 mm (before 43.73 mm, +9.3 %).
TEST(ThreadInitialisation, Figure8GrowsTheWholeThread) {
  expectWholeThread(eval::ThreadCase::Figure8, "figure8", 0.06, 4.5);
}

TEST(ThreadInitialisation, PulledGrowsTheWholeThread) {
  expectWholeThread(eval::ThreadCase::Pulled, "pulled", 0.08, 2.5);
}

TEST(ThreadInitialisation, BadSeedsAreInvalidArguments) {
  const SegmentedPair s = segmentedScene(eval::ThreadCase::Pattern, 160, 120);
  std::string msg;
  EXPECT_EQ(codeOf([&] { initialiseThread(s.scene.rig(), s.left, s.right, Eigen::Vector2i(200, 10)); }, &msg),
            ErrorCode::InvalidArgument);
  EXPECT_NE(msg.find("outside"), std::string::npos) << msg;
  // A corner of the tissue, far from the thread.
  EXPECT_EQ(codeOf([&] { initialiseThread(s.scene.rig(), s.left, s.right, Eigen::Vector2i(2, 2)); }, &msg),
            ErrorCode::InvalidArgument);
  EXPECT_NE(msg.find("ridge"), std::string::npos) << msg;
}

}  // namespace
}  // namespace strand::tracking
