// Length change at the ends of the thread model (tracking/thread_ends.hpp):
// cutting and continuing keep the rest of the curve exactly, and the length
// changes by the requested arc length.
#include <gtest/gtest.h>

#include <cmath>

#include "strand/error.hpp"
#include "strand/tracking/thread_ends.hpp"
#include "strand/tracking/thread_fit.hpp"

namespace strand::tracking {
namespace {

// A wavy 3-D curve about 60 mm long with 9 control points.
ThreadCurve wavy() {
  Eigen::Matrix3Xd q(3, 200);
  for (int k = 0; k < 200; ++k) {
    const double s = k / 199.0;
    q.col(k) = Eigen::Vector3d(50.0 * s, 8.0 * std::sin(5.0 * s), 250.0 + 5.0 * std::cos(3.0 * s));
  }
  return fitThreadCurve(q, 9).curve;
}

// The largest distance from the points of `part` to the curve `whole`
// (dense nearest samples).
double distanceOnto(const ThreadCurve& part, const ThreadCurve& whole) {
  const Eigen::Matrix3Xd w = whole.points(whole.evenlySpacedParameters(20000));
  const Eigen::Matrix3Xd p = part.points(part.evenlySpacedParameters(400));
  double worst = 0.0;
  for (Eigen::Index i = 0; i < p.cols(); ++i)
    worst = std::max(worst, std::sqrt((w.colwise() - p.col(i)).colwise().squaredNorm().minCoeff()));
  return worst;
}

TEST(ThreadEnds, ShorteningCutsTheCurveAndKeepsItsShape) {
  const ThreadCurve c = wavy();
  for (double cut : {0.3, 4.0, 11.0}) {
    const ThreadCurve end = moveEnds(c, 0.0, -cut), start = moveEnds(c, -cut, 0.0);
    EXPECT_NEAR(end.length(), c.length() - cut, 1e-6) << cut;
    EXPECT_NEAR(start.length(), c.length() - cut, 1e-6) << cut;
    EXPECT_LT(distanceOnto(end, c), 2e-3) << cut;  // the dense sampling's own gap
    EXPECT_LT(distanceOnto(start, c), 2e-3) << cut;
    EXPECT_LT((end.point(0.0) - c.point(0.0)).norm(), 1e-9);
    EXPECT_LT((start.point(1.0) - c.point(1.0)).norm(), 1e-9);
    EXPECT_LT((end.point(1.0) - c.point(c.parameterAtArcLength(c.length() - cut))).norm(), 1e-6);
    // The cut passes knots only: the count never grows.
    EXPECT_LE(end.controlCount(), c.controlCount());
  }
  EXPECT_LT(moveEnds(c, 0.0, -11.0).controlCount(), c.controlCount());
  // At least a quarter is kept.
  EXPECT_NEAR(moveEnds(c, 0.0, -1000.0).length(), 0.25 * c.length(), 1e-6);
}

TEST(ThreadEnds, GrowingContinuesTheEndSpan) {
  const ThreadCurve c = wavy();
  for (double grow : {0.2, 1.5, 4.0}) {
    const ThreadCurve g = moveEnds(c, grow, grow);
    EXPECT_EQ(g.controlCount(), c.controlCount());
    EXPECT_NEAR(g.length(), c.length() + 2.0 * grow, 0.02 * grow) << grow;
    // The old curve is part of the new one.
    EXPECT_LT(distanceOnto(c, g), 2e-3) << grow;
    // Continued along the tangent: the new end lies ahead of the old one.
    const Eigen::Vector3d t = c.derivative(1.0).normalized();
    EXPECT_GT((g.point(1.0) - c.point(1.0)).dot(t), 0.95 * grow) << grow;
  }
  // Growing then cutting back gives the same curve.
  const ThreadCurve back = moveEnds(moveEnds(c, 0.0, 3.0), 0.0, -3.0);
  EXPECT_NEAR(back.length(), c.length(), 0.01);
  EXPECT_LT(distanceOnto(back, c), 0.01);
  EXPECT_THROW(moveEnds(c, std::nan(""), 0.0), Error);
}

TEST(ThreadEnds, ReversedRunsTheOtherWay) {
  const ThreadCurve c = wavy();
  const ThreadCurve r = reversed(c);
  for (double u : {0.0, 0.13, 0.5, 0.77, 1.0}) EXPECT_LT((r.point(u) - c.point(1.0 - u)).norm(), 1e-9) << u;
  EXPECT_NEAR(r.length(), c.length(), 1e-9);
}

}  // namespace
}  // namespace strand::tracking
