// Epipolar matching (Eq. 3.4): Hartley-Sturm correction against
// cv::correctMatches on random rigs, the analytic rectified case, and bad F.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <iomanip>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <random>

#include "strand/error.hpp"
#include "strand/eval/synthetic_target.hpp"
#include "strand/geometry/camera_model.hpp"
#include "strand/geometry/epipolar.hpp"

using namespace strand;
using namespace strand::geometry;

namespace {

// Random rigs from near-rectified (epipoles far away) to strongly verged.
StereoRig randomRig(std::mt19937& rng, double verge) {
  std::uniform_real_distribution<double> u(-1, 1), f(500, 1200);
  StereoRig rig;
  for (Intrinsics* c : {&rig.left, &rig.right}) {
    const double fx = f(rng);
    c->K << fx, 0, 320 + 20 * u(rng), 0, fx, 240 + 20 * u(rng), 0, 0, 1;
    c->width = 640;
    c->height = 480;
  }
  const Eigen::Vector3d centre(100 + 50 * u(rng), 20 * u(rng), 20 * u(rng));
  const Eigen::Vector3d target(verge * centre.x(), 30 * u(rng), 800);
  rig.rightFromLeft =
      eval::lookAt(centre, target + Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0.05 * u(rng), 1, 0));
  updateEpipolar(rig);
  return rig;
}

// The least squaredError over the pencil of epipolar lines, found by
// brute force: the left line runs through the left epipole and the point
// xl + s m (m across the direction to the epipole), s sampled finely over a
// range that must hold the optimum, then golden-section refined. An
// independent check of optimality, well conditioned even for far epipoles.
double bruteForceCost(const Eigen::Matrix3d& F, const Eigen::Vector2d& xl, const Eigen::Vector2d& xr,
                      double range) {
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(F, Eigen::ComputeFullV);
  const Eigen::Vector3d e = svd.matrixV().col(2);
  // Direction from xl towards the epipole (finite or not).
  const Eigen::Vector2d towards = (e.head<2>() - xl * e.z()).normalized() * (e.z() >= 0 ? 1 : -1);
  const Eigen::Vector2d m(-towards.y(), towards.x());
  auto dist2 = [](const Eigen::Vector3d& l, const Eigen::Vector2d& p) {
    const double d = l.dot(p.homogeneous());
    return d * d / (l.x() * l.x() + l.y() * l.y());
  };
  auto cost = [&](double sv) {
    const Eigen::Vector3d x = (xl + sv * m).homogeneous();
    return dist2(e.cross(x), xl) + dist2(F * x, xr);
  };
  const int n = 40000;
  double best = 1e300, bestS = 0;
  for (int i = 0; i <= n; ++i) {
    const double sv = -range + 2 * range * i / n;
    const double c = cost(sv);
    if (c < best) {
      best = c;
      bestS = sv;
    }
  }
  double lo = bestS - 2 * range / n, hi = bestS + 2 * range / n;
  for (int it = 0; it < 100; ++it) {
    const double m1 = lo + (hi - lo) * 0.381966, m2 = hi - (hi - lo) * 0.381966;
    if (cost(m1) < cost(m2))
      hi = m2;
    else
      lo = m1;
  }
  return std::min(best, cost(0.5 * (lo + hi)));
}

}  // namespace

TEST(StereoEpipolar, AgreesWithCvCorrectMatchesOnRandomCases) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> xy(-200, 200), z(400, 1500), verge(0, 1);
  std::normal_distribution<double> noise(0, 1);
  double worst = 0;
  int cases = 0, within = 0, lower = 0;
  for (int r = 0; r < 40; ++r) {
    const StereoRig rig = randomRig(rng, verge(rng));
    std::vector<cv::Point2d> l, rr;
    std::vector<Eigen::Vector2d> el, er;
    for (int i = 0; i < 25; ++i) {
      const Eigen::Vector3d X(xy(rng), xy(rng), z(rng));
      const double s = (i % 5) * 1.5;  // 0 .. 6 px of noise
      const Eigen::Vector2d pl = projectPixel(leftView(rig), X) + s * Eigen::Vector2d(noise(rng), noise(rng));
      const Eigen::Vector2d pr =
          projectPixel(rightView(rig), X) + s * Eigen::Vector2d(noise(rng), noise(rng));
      el.push_back(pl);
      er.push_back(pr);
      l.emplace_back(pl.x(), pl.y());
      rr.emplace_back(pr.x(), pr.y());
    }
    cv::Mat F;
    cv::eigen2cv(rig.F, F);
    cv::Mat nl, nr;
    cv::correctMatches(F, cv::Mat(l).reshape(2, 1), cv::Mat(rr).reshape(2, 1), nl, nr);
    const auto ours = correctMatches(rig.F, el, er);
    for (std::size_t i = 0; i < ours.size(); ++i) {
      const cv::Vec2d cl = nl.at<cv::Vec2d>(0, static_cast<int>(i)),
                      cr = nr.at<cv::Vec2d>(0, static_cast<int>(i));
      const double diff = std::max((ours[i].left - Eigen::Vector2d(cl[0], cl[1])).norm(),
                                   (ours[i].right - Eigen::Vector2d(cr[0], cr[1])).norm());
      worst = std::max(worst, diff);
      ++cases;
      // cv::correctMatches' root finder is good to ~1e-5 px at large noise,
      // where the cost is flat along the pencil (optimality itself is
      // checked by brute force below).
      const Eigen::Vector2d ql(cl[0], cl[1]), qr(cr[0], cr[1]);
      const double cvCost = (ql - el[i]).squaredNorm() + (qr - er[i]).squaredNorm();
      if (diff <= 1e-6) ++within;
      if (ours[i].squaredError < cvCost) ++lower;
    }
  }
  std::printf(
      "Hartley-Sturm vs cv::correctMatches: %d pairs, %d within 1e-6 px, worst difference %.3g px, "
      "ours lower-cost in %d\n",
      cases, within, worst, lower);
  EXPECT_LT(worst, 1e-4);
  EXPECT_GE(within, cases * 95 / 100);
}

TEST(StereoEpipolar, CorrectedPairIsOnEpipolarLinesAndOptimal) {
  std::mt19937 rng(12);
  std::uniform_real_distribution<double> xy(-200, 200), z(400, 1500), verge(0, 1), ang(0, 6.283185307179586);
  std::normal_distribution<double> noise(0, 2);
  for (int r = 0; r < 20; ++r) {
    const StereoRig rig = randomRig(rng, verge(rng));
    for (int i = 0; i < 10; ++i) {
      const Eigen::Vector3d X(xy(rng), xy(rng), z(rng));
      const Eigen::Vector2d pl = projectPixel(leftView(rig), X) + Eigen::Vector2d(noise(rng), noise(rng));
      const Eigen::Vector2d pr = projectPixel(rightView(rig), X) + Eigen::Vector2d(noise(rng), noise(rng));
      const CorrectedMatch m = correctMatch(rig.F, pl, pr);
      // On corresponding epipolar lines: distance of the corrected right
      // point from the corrected left point's line.
      const Eigen::Vector3d line = epipolarLineRight(rig.F, m.left);
      EXPECT_LT(std::abs(line.dot(m.right.homogeneous())), 1e-8);
      EXPECT_NEAR(m.epipolarError, m.distanceLeft + m.distanceRight, 1e-12);
      EXPECT_NEAR(m.squaredError, m.distanceLeft * m.distanceLeft + m.distanceRight * m.distanceRight, 1e-9);
      // No pair of corresponding epipolar lines is closer.
      const double brute = bruteForceCost(rig.F, pl, pr, 40.0);
      // Equal to the rounding of the brute-force evaluation (far epipoles).
      EXPECT_LE(m.squaredError, brute * (1 + 1e-7) + 1e-12)
          << std::setprecision(15) << m.squaredError << " " << brute;
      EXPECT_GE(m.squaredError, brute * (1 - 1e-7) - 1e-12);
      // Sampson's first-order value is close at this noise.
      const double sampson = sampsonError(rig.F, pl, pr);
      EXPECT_LE(m.squaredError, sampson * 1.05 + 1e-9);
      EXPECT_GE(m.squaredError, sampson * 0.95 - 1e-9);
    }
  }
}

TEST(StereoEpipolar, RectifiedPairMovesEachPointHalfway) {
  // Pure x translation, equal K: epipolar lines are the rows, so the optimum
  // puts both points on the mean row and Eq. 3.4's error is |v_l - v_r|.
  StereoRig rig;
  rig.left.K << 700, 0, 320, 0, 700, 240, 0, 0, 1;
  rig.right.K = rig.left.K;
  rig.rightFromLeft.t = Eigen::Vector3d(-120, 0, 0);
  updateEpipolar(rig);
  const CorrectedMatch m = correctMatch(rig.F, {300, 200}, {250, 203});
  EXPECT_NEAR(m.left.y(), 201.5, 1e-9);
  EXPECT_NEAR(m.right.y(), 201.5, 1e-9);
  EXPECT_NEAR(m.left.x(), 300, 1e-9);
  EXPECT_NEAR(m.right.x(), 250, 1e-9);
  EXPECT_NEAR(m.epipolarError, 3.0, 1e-9);
  EXPECT_NEAR(m.squaredError, 4.5, 1e-9);
  EXPECT_TRUE(isEpipolarMatch(rig.F, {300, 200}, {250, 203}, 3.5));
  EXPECT_FALSE(isEpipolarMatch(rig.F, {300, 200}, {250, 203}, 2.5));
  const CorrectedMatch exact = correctMatch(rig.F, {300, 200}, {250, 200});
  EXPECT_NEAR(exact.epipolarError, 0.0, 1e-9);
}

TEST(StereoEpipolar, BadFundamentalMatrixIsAnError) {
  const Eigen::Vector2d a(100, 100), b(120, 100);
  auto expectError = [&](const Eigen::Matrix3d& F, const std::string& mention) {
    try {
      correctMatch(F, a, b);
      FAIL() << "expected an error mentioning " << mention;
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), ErrorCode::InvalidArgument);
      EXPECT_NE(std::string(e.what()).find(mention), std::string::npos) << e.what();
    }
  };
  expectError(Eigen::Matrix3d::Zero(), "zero");
  expectError(Eigen::Matrix3d::Identity(), "rank 3");
  Eigen::Matrix3d rank1 = Eigen::Vector3d(1, 2, 3) * Eigen::RowVector3d(0.5, -1, 2);
  expectError(rank1, "singular");
  Eigen::Matrix3d nan = Eigen::Matrix3d::Zero();
  nan(0, 0) = std::nan("");
  expectError(nan, "not finite");
  StereoRig rig;
  rig.left.K = rig.right.K = Eigen::Vector3d(500, 500, 1).asDiagonal();
  rig.rightFromLeft.t = Eigen::Vector3d(1, 0, 0);
  updateEpipolar(rig);
  EXPECT_THROW(correctMatch(rig.F, Eigen::Vector2d(std::nan(""), 0), b), Error);
  EXPECT_THROW(correctMatches(rig.F, {a, a}, {b}), Error);
  EXPECT_THROW(isEpipolarMatch(rig.F, a, b, -1), Error);
}
