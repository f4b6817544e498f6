// Needle axis and tip from a moving region (host/lib/motion_region_axis.cpp).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>

#include "strand/error.hpp"
#include "strand/eval/synthetic_motion.hpp"
#include "strand/motion/region_axis.hpp"

using namespace strand;
using namespace strand::motion;

namespace {

constexpr double kPi = 3.14159265358979323846;

double angleBetweenDeg(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)) * 180.0 / kPi;
}

eval::NeedleFlow band(double angleDeg, Eigen::Vector2d entry, double length, double width) {
  eval::NeedleFlowScene s;
  s.width = 160;
  s.height = 120;
  s.entry = entry;
  s.angleDeg = angleDeg;
  s.length = length;
  s.bandWidth = width;
  return eval::makeNeedleFlow(s);
}

}  // namespace

TEST(MotionAxis, BandDirectionAndTip) {
  // Rasterised 70 x 6 px bands at every 15 degrees, inside a 160x120 image.
  // Rasterisation moves each half of the band's pixel set across the axis
  // by up to ~0.3 px (ragged ends and edges), 35 px apart: an axis error up
  // to atan(0.6 / 35) ~ 1 degree (measured worst: 0.66). The tip is where
  // the axis leaves the last pixels of the band, within half a pixel of the
  // true end along the axis plus the centroid's sub-pixel offset: 1 px.
  double worstAngle = 0, worstTip = 0;
  for (double deg = 0; deg < 360; deg += 15) {
    const Eigen::Vector2d d(std::cos(deg * kPi / 180), std::sin(deg * kPi / 180));
    const Eigen::Vector2d entry = Eigen::Vector2d(80, 60) - 35 * d;
    const eval::NeedleFlow f = band(deg, entry, 70, 6);
    // Reference: the insertion direction give or take 60 degrees.
    const Eigen::Vector2d ref(std::cos((deg + 60) * kPi / 180), std::sin((deg + 60) * kPi / 180));
    const RegionAxis a = regionAxis(f.truth, ref);
    ASSERT_EQ(a.status, AxisStatus::Ok) << deg;
    EXPECT_TRUE(a.oriented);
    EXPECT_EQ(a.area, f.truth.count());
    worstAngle = std::max(worstAngle, angleBetweenDeg(a.direction, f.direction));
    worstTip = std::max(worstTip, (a.tip - f.tip).norm());
    EXPECT_GT(a.majorStd, 5 * a.minorStd) << deg;
  }
  std::printf("worst axis error %.3f deg, worst tip error %.3f px\n", worstAngle, worstTip);
  EXPECT_LT(worstAngle, 1.0);
  EXPECT_LT(worstTip, 1.0);
}

TEST(MotionAxis, ReferenceChoosesTheEnd) {
  const eval::NeedleFlow f = band(30, {30, 30}, 60, 5);
  const RegionAxis forward = regionAxis(f.truth, f.direction);
  const RegionAxis backward = regionAxis(f.truth, -f.direction);
  ASSERT_TRUE(forward.valid() && backward.valid());
  EXPECT_NEAR((forward.direction + backward.direction).norm(), 0.0, 1e-12);
  EXPECT_LT((forward.tip - f.tip).norm(), 1.0);
  // Followed backwards the axis leaves the band at the insertion point.
  EXPECT_LT((backward.tip - Eigen::Vector2d(30, 30)).norm(), 1.0);
}

TEST(MotionAxis, ZeroReferenceGivesACanonicalUnorientedAxis) {
  const eval::NeedleFlow f = band(200, {120, 80}, 60, 5);  // points left and up
  const RegionAxis a = regionAxis(f.truth, Eigen::Vector2d::Zero());
  ASSERT_TRUE(a.valid());
  EXPECT_FALSE(a.oriented);
  EXPECT_GT(a.direction.x(), 0);
  EXPECT_LT(angleBetweenDeg(a.direction, -f.direction), 0.5);
}

TEST(MotionAxis, EmptyAndDegenerateRegionsAreFlagged) {
  LabelMask m(40, 30);
  RegionAxis a = regionAxis(m, {1, 0});
  EXPECT_EQ(a.status, AxisStatus::Empty);
  EXPECT_EQ(a.area, 0u);
  EXPECT_FALSE(a.valid());
  m.set(7, 9, true);
  a = regionAxis(m, {1, 0});
  EXPECT_EQ(a.status, AxisStatus::Degenerate);
  EXPECT_EQ(a.centroid, Eigen::Vector2d(7, 9));
  // A rasterised disk has exactly equal principal variances: no axis.
  LabelMask disk(40, 30);
  for (int y = 0; y < 30; ++y)
    for (int x = 0; x < 40; ++x) disk.set(x, y, std::hypot(x - 20.0, y - 15.0) <= 8.0);
  EXPECT_EQ(regionAxis(disk, {1, 0}).status, AxisStatus::Degenerate);
  // Two pixels are a line: axis and tip exist.
  LabelMask two(40, 30);
  two.set(10, 10, true);
  two.set(11, 10, true);
  a = regionAxis(two, {1, 0});
  ASSERT_TRUE(a.valid());
  EXPECT_NEAR(a.direction.x(), 1.0, 1e-12);
  EXPECT_NEAR(a.tip.x(), 11.5, 0.05);
  // Two parallel bars: the axis runs between them and meets neither.
  LabelMask bars(80, 40);
  for (int x = 10; x < 70; ++x) {
    bars.set(x, 10, true);
    bars.set(x, 30, true);
  }
  a = regionAxis(bars, {1, 0});
  EXPECT_EQ(a.status, AxisStatus::NoTip);
  EXPECT_NEAR(a.direction.x(), 1.0, 1e-12);
  EXPECT_STREQ(toString(a.status), "no-tip");
}

TEST(MotionAxis, NonFiniteReferenceIsAnError) {
  try {
    regionAxis(LabelMask(4, 4, 1), {std::numeric_limits<double>::quiet_NaN(), 0});
    FAIL() << "accepted a NaN reference";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::InvalidArgument);
    EXPECT_NE(std::string(e.what()).find("reference"), std::string::npos);
  }
}
