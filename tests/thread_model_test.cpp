// The thread model (Jackson 2016, section 3.4): a clamped cubic B-spline in
// mm, its arc length, derivatives, basis matrix A(u) (Eq. 3.12), knot
// insertion and removal, and the least-squares fit to ordered 3-D points.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cmath>
#include <numbers>
#include <vector>

#include "strand/error.hpp"
#include "strand/tracking/thread_curve.hpp"
#include "strand/tracking/thread_fit.hpp"
#include "strand/tracking/thread_knots.hpp"

namespace strand::tracking {
namespace {

constexpr double kPi = std::numbers::pi;

// A 3-D curve that is not planar, with uneven control spacing.
Eigen::Matrix3Xd wavyControls() {
  Eigen::Matrix3Xd c(3, 9);
  c << 0, 10, 22, 30, 41, 50, 63, 70, 80,  //
      0, 8, -3, 12, 4, -6, 9, 2, 5,        //
      100, 103, 99, 105, 101, 96, 104, 100, 102;
  return c;
}

Eigen::Matrix3Xd helixPoints(double radius, double pitch, double turns, int count) {
  Eigen::Matrix3Xd q(3, count);
  for (int i = 0; i < count; ++i) {
    const double t = 2 * kPi * turns * i / (count - 1);
    q.col(i) << radius * std::cos(t), radius * std::sin(t), 80.0 + pitch * t / (2 * kPi);
  }
  return q;
}

double polylineLength(const ThreadCurve& c, int segments) {
  double len = 0;
  Eigen::Vector3d prev = c.point(0);
  for (int i = 1; i <= segments; ++i) {
    const Eigen::Vector3d p = c.point(static_cast<double>(i) / segments);
    len += (p - prev).norm();
    prev = p;
  }
  return len;
}

TEST(ThreadModel, EndsAreTheEndControlPoints) {
  const ThreadCurve c(wavyControls());
  EXPECT_LT((c.point(0) - wavyControls().col(0)).norm(), 1e-12);
  EXPECT_LT((c.point(1) - wavyControls().col(8)).norm(), 1e-12);
  EXPECT_EQ(c.knots().size(), 9 + 4);
}

TEST(ThreadModel, CircleArcFitRecoversItsLength) {
  const double radius = 30, angle = 1.5 * kPi;
  Eigen::Matrix3Xd q(3, 200);
  for (int i = 0; i < q.cols(); ++i) {
    const double t = angle * i / (q.cols() - 1);
    q.col(i) << 10 + radius * std::cos(t), -5 + radius * std::sin(t), 120;
  }
  const ThreadFit fit = fitThreadCurve(q, 12);
  const double truth = radius * angle;
  EXPECT_LT(std::fabs(fit.curve.length() - truth) / truth, 1e-3) << fit.curve.length() << " vs " << truth;
  EXPECT_LT(fit.maxMm, 0.05);
  EXPECT_LT((fit.curve.point(0) - q.col(0)).norm(), 1e-12);
  EXPECT_LT((fit.curve.point(1) - q.col(q.cols() - 1)).norm(), 1e-12);
}

TEST(ThreadModel, HelixFitRecoversItsLength) {
  const double radius = 10, pitch = 6, turns = 3;
  const ThreadFit fit = fitThreadCurve(helixPoints(radius, pitch, turns, 400), 30);
  const double truth = turns * std::hypot(2 * kPi * radius, pitch);
  EXPECT_LT(std::fabs(fit.curve.length() - truth) / truth, 1e-3) << fit.curve.length() << " vs " << truth;
  // Too few control points cannot follow three turns: the test can fail.
  const ThreadFit coarse = fitThreadCurve(helixPoints(radius, pitch, turns, 400), 6);
  EXPECT_GT(std::fabs(coarse.curve.length() - truth) / truth, 1e-2);
}

TEST(ThreadModel, LengthAgreesWithADensePolyline) {
  const ThreadCurve c(wavyControls());
  const double dense = polylineLength(c, 200000);
  EXPECT_NEAR(c.length(), dense, 1e-6 * dense);
  EXPECT_NEAR(c.arcLength(0.2, 0.7) + c.arcLength(0.7, 0.2), 0.0, 1e-12);
  EXPECT_NEAR(c.arcLength(0, 0.3) + c.arcLength(0.3, 1), c.length(), 1e-9);
}

TEST(ThreadModel, DerivativesMatchFiniteDifferences) {
  const ThreadCurve c(wavyControls());
  const double h = 1e-5;
  // Away from the knots (k / 6), where the third derivative jumps.
  for (double u : {0.05, 0.21, 0.47, 0.77, 0.93}) {
    const Eigen::Vector3d fd1 = (c.point(u + h) - c.point(u - h)) / (2 * h);
    const Eigen::Vector3d fd2 = (c.derivative(u + h, 1) - c.derivative(u - h, 1)) / (2 * h);
    const Eigen::Vector3d fd3 = (c.derivative(u + h, 2) - c.derivative(u - h, 2)) / (2 * h);
    EXPECT_LT((c.derivative(u, 1) - fd1).norm(), 1e-6 * c.derivative(u, 1).norm()) << "u " << u;
    EXPECT_LT((c.derivative(u, 2) - fd2).norm(), 1e-6 * c.derivative(u, 2).norm()) << "u " << u;
    EXPECT_LT((c.derivative(u, 3) - fd3).norm(), 1e-4 * c.derivative(u, 3).norm() + 1e-6) << "u " << u;
  }
  EXPECT_THROW(c.derivative(0.5, 4), Error);
}

TEST(ThreadModel, FrameIsOrthonormalAndFollowsTheTangent) {
  const ThreadCurve c(wavyControls());
  for (double u : {0.0, 0.3, 0.6, 1.0}) {
    const geometry::CurveFrame f = c.frame(u);
    EXPECT_NEAR(f.tangent.norm(), 1, 1e-12);
    EXPECT_NEAR(f.normal.norm(), 1, 1e-12);
    EXPECT_NEAR(f.tangent.dot(f.normal), 0, 1e-12);
    EXPECT_LT((f.binormal - f.tangent.cross(f.normal)).norm(), 1e-12);
    EXPECT_LT((f.tangent - c.derivative(u).normalized()).norm(), 1e-12);
    // The normal points to the side the curve bends to.
    EXPECT_GT(f.normal.dot(c.derivative(u, 2)), 0) << "u " << u;
  }
}

TEST(ThreadModel, ParameterAtArcLengthGivesThatArcLength) {
  const ThreadCurve c(wavyControls());
  for (double s : {0.0, 0.5, 7.25, 33.0, 60.0, c.length() - 1e-3, c.length()}) {
    const double u = c.parameterAtArcLength(s);
    EXPECT_NEAR(c.arcLength(0, u), s, 1e-9) << "s " << s;
  }
  EXPECT_EQ(c.parameterAtArcLength(-1), 0.0);
  EXPECT_EQ(c.parameterAtArcLength(c.length() + 1), 1.0);
}

TEST(ThreadModel, PointsEveryMillimetreAreOneMillimetreApartAlongTheCurve) {
  const ThreadCurve c(wavyControls());
  const std::vector<double> u = c.parametersEvery(1.0);
  ASSERT_EQ(u.size(), static_cast<std::size_t>(std::floor(c.length())) + 2);
  for (std::size_t i = 1; i + 1 < u.size(); ++i) EXPECT_NEAR(c.arcLength(u[i - 1], u[i]), 1.0, 1e-9);
  EXPECT_EQ(u.back(), 1.0);
  EXPECT_LT(c.arcLength(u[u.size() - 2], u.back()), 1.0);
  const Eigen::Matrix3Xd p = c.pointsEvery(1.0);
  EXPECT_EQ(p.cols(), static_cast<Eigen::Index>(u.size()));
  // Chords of 1 mm arcs of a gently bending curve are just under 1 mm.
  EXPECT_NEAR((p.col(1) - p.col(0)).norm(), 1.0, 1e-2);
  EXPECT_THROW(c.parametersEvery(0), Error);
}

TEST(ThreadModel, BasisMatrixTimesControlPointsIsEvaluation) {
  const ThreadCurve c(wavyControls());
  const std::vector<double> u = c.evenlySpacedParameters(41);
  ASSERT_EQ(u.size(), 41u);
  EXPECT_NEAR(c.arcLength(u[10], u[11]), c.length() / 40, 1e-9);
  const Eigen::MatrixXd A = c.basisMatrix(u);
  ASSERT_EQ(A.rows(), 41);
  ASSERT_EQ(A.cols(), c.controlCount());
  const Eigen::MatrixXd P = A * c.controlPoints().transpose();
  const Eigen::Matrix3Xd expected = c.points(u);
  EXPECT_LT((P - expected.transpose()).cwiseAbs().maxCoeff(), 1e-12);
  // Unit weights: the denominator of Eq. 3.2 is 1 (partition of unity).
  EXPECT_LT((A.rowwise().sum().array() - 1.0).abs().maxCoeff(), 1e-12);
  EXPECT_GE(A.minCoeff(), 0.0);
}

TEST(ThreadModel, KnotInsertionLeavesTheCurveUnchanged) {
  ThreadCurve c(wavyControls());
  const int before = c.controlCount();
  // A new knot, a knot inserted twice, and an existing uniform knot (1/6).
  for (double u : {0.37, 0.37, 1.0 / 6.0, 0.9}) {
    const ThreadCurve d = insertKnot(c, u);
    EXPECT_EQ(d.controlCount(), c.controlCount() + 1);
    EXPECT_LT(maxDeviation(c, d), 1e-9) << "u " << u;
    EXPECT_NEAR(d.length(), c.length(), 1e-9);
    c = d;
  }
  EXPECT_EQ(c.controlCount(), before + 4);
  // Multiplicity 3 already (0.37 twice plus once more): a fourth would cut the curve.
  c = insertKnot(c, 0.37);
  EXPECT_THROW(insertKnot(c, 0.37), Error);
  EXPECT_THROW(insertKnot(c, 0.0), Error);
  EXPECT_THROW(insertKnot(c, 1.0), Error);
}

TEST(ThreadModel, KnotRemovalUndoesInsertionAndRespectsTheTolerance) {
  const ThreadCurve c(wavyControls());
  const ThreadCurve inserted = insertKnot(c, 0.42);
  const std::optional<KnotRemoval> back = removeKnot(inserted, 0.42, 1e-9);
  ASSERT_TRUE(back.has_value());
  EXPECT_EQ(back->curve.controlCount(), c.controlCount());
  EXPECT_LT(back->deviationMm, 1e-9);
  EXPECT_LT((back->curve.controlPoints() - c.controlPoints()).cwiseAbs().maxCoeff(), 1e-9);

  // A knot the shape needs: not removable within 1 micrometre, removable
  // within a loose tolerance, and then no farther off than that tolerance.
  const double knot = c.knots()(5);
  EXPECT_FALSE(removeKnot(c, knot, 1e-3).has_value());
  const std::optional<KnotRemoval> loose = removeKnot(c, knot, 50.0);
  ASSERT_TRUE(loose.has_value());
  EXPECT_EQ(loose->curve.controlCount(), c.controlCount() - 1);
  EXPECT_GT(loose->deviationMm, 1e-3);
  EXPECT_LE(loose->deviationMm, 50.0);
  EXPECT_NEAR(loose->deviationMm, maxDeviation(c, loose->curve), 1e-12);
  EXPECT_THROW(removeKnot(c, 0.4242, 1.0), Error);  // not a knot
}

TEST(ThreadModel, BadInputIsRejected) {
  EXPECT_THROW(ThreadCurve(Eigen::Matrix3Xd::Zero(3, 3)), Error);
  Eigen::Matrix3Xd nan = wavyControls();
  nan(1, 2) = std::nan("");
  EXPECT_THROW(ThreadCurve{nan}, Error);
  Eigen::VectorXd k = ThreadCurve::uniformKnots(9);
  k(5) = 0.9;  // decreasing
  EXPECT_THROW(ThreadCurve(wavyControls(), k), Error);
  EXPECT_THROW(ThreadCurve(wavyControls(), ThreadCurve::uniformKnots(8)), Error);
  EXPECT_THROW(fitThreadCurve(helixPoints(10, 5, 1, 5), 6), Error);       // fewer points than controls
  EXPECT_THROW(fitThreadCurve(Eigen::Matrix3Xd::Ones(3, 20), 5), Error);  // all one point
}

}  // namespace
}  // namespace strand::tracking
