// Triangulation: DLT against cv::triangulatePoints, the refined point
// against the two-view optimum (Hartley-Sturm + DLT), error against image
// noise against the first-order covariance, and degenerate input.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <random>

#include "strand/error.hpp"
#include "strand/eval/synthetic_target.hpp"
#include "strand/geometry/camera_model.hpp"
#include "strand/geometry/epipolar.hpp"
#include "strand/geometry/triangulation.hpp"

using namespace strand;
using namespace strand::geometry;

namespace {

StereoRig randomRig(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1, 1), f(600, 1200);
  StereoRig rig;
  for (Intrinsics* c : {&rig.left, &rig.right}) {
    const double fx = f(rng);
    c->K << fx, 0, 320 + 20 * u(rng), 0, fx * (1 + 0.01 * u(rng)), 240 + 20 * u(rng), 0, 0, 1;
    c->width = 640;
    c->height = 480;
  }
  const Eigen::Vector3d centre(150 + 50 * u(rng), 20 * u(rng), 20 * u(rng));
  rig.rightFromLeft = eval::lookAt(centre, Eigen::Vector3d(centre.x() * 0.5, 20 * u(rng), 800),
                                   Eigen::Vector3d(0.03 * u(rng), 1, 0));
  updateEpipolar(rig);
  return rig;
}

}  // namespace

TEST(StereoTriangulation, DltAgreesWithCvTriangulatePoints) {
  std::mt19937 rng(21);
  std::uniform_real_distribution<double> xy(-200, 200), z(400, 1500);
  std::normal_distribution<double> noise(0, 1);
  double worst = 0;
  for (int r = 0; r < 30; ++r) {
    const StereoRig rig = randomRig(rng);
    const Matrix34d P1 = projectionMatrix(leftView(rig)), P2 = projectionMatrix(rightView(rig));
    std::vector<cv::Point2d> a, b;
    std::vector<Eigen::Vector2d> ea, eb;
    for (int i = 0; i < 30; ++i) {
      const Eigen::Vector3d X(xy(rng), xy(rng), z(rng));
      const double s = (i % 3) * 1.0;  // 0, 1, 2 px of noise
      ea.push_back(projectPixel(leftView(rig), X) + s * Eigen::Vector2d(noise(rng), noise(rng)));
      eb.push_back(projectPixel(rightView(rig), X) + s * Eigen::Vector2d(noise(rng), noise(rng)));
      a.emplace_back(ea.back().x(), ea.back().y());
      b.emplace_back(eb.back().x(), eb.back().y());
    }
    cv::Mat cP1, cP2, X4;
    cv::eigen2cv(P1, cP1);
    cv::eigen2cv(P2, cP2);
    cv::triangulatePoints(cP1, cP2, a, b, X4);
    for (int i = 0; i < X4.cols; ++i) {
      const Eigen::Vector3d cvX(X4.at<double>(0, i) / X4.at<double>(3, i),
                                X4.at<double>(1, i) / X4.at<double>(3, i),
                                X4.at<double>(2, i) / X4.at<double>(3, i));
      const Eigen::Vector3d ours =
          triangulateDlt({P1, P2}, {ea[static_cast<std::size_t>(i)], eb[static_cast<std::size_t>(i)]});
      worst = std::max(worst, (ours - cvX).norm() / cvX.norm());
    }
  }
  std::printf("DLT vs cv::triangulatePoints: worst relative difference %.3g\n", worst);
  EXPECT_LT(worst, 1e-9);
}

TEST(StereoTriangulation, RefinedPointIsTheTwoViewOptimum) {
  // For two distortion-free views the reprojection-error minimum is the DLT
  // of the Hartley-Sturm-corrected pair (its rays meet exactly).
  std::mt19937 rng(22);
  std::uniform_real_distribution<double> xy(-200, 200), z(400, 1500);
  std::normal_distribution<double> noise(0, 1.5);
  double worst = 0;
  for (int r = 0; r < 20; ++r) {
    const StereoRig rig = randomRig(rng);
    for (int i = 0; i < 20; ++i) {
      const Eigen::Vector3d X(xy(rng), xy(rng), z(rng));
      const Eigen::Vector2d l = projectPixel(leftView(rig), X) + Eigen::Vector2d(noise(rng), noise(rng));
      const Eigen::Vector2d rr = projectPixel(rightView(rig), X) + Eigen::Vector2d(noise(rng), noise(rng));
      const TriangulatedPoint t = triangulate(rig, l, rr);
      EXPECT_TRUE(t.converged);
      const CorrectedMatch m = correctMatch(rig.F, l, rr);
      const Eigen::Vector3d opt = triangulateDlt(
          {projectionMatrix(leftView(rig)), projectionMatrix(rightView(rig))}, {m.left, m.right});
      worst = std::max(worst, (t.X - opt).norm() / opt.norm());
      // The refined cost is the corrected pair's squared distance.
      EXPECT_NEAR(t.rmsReprojection * t.rmsReprojection * 4, m.squaredError, 1e-6 * (1 + m.squaredError));
      // And never worse than the DLT's.
      const Eigen::Vector3d dlt =
          triangulateDlt({projectionMatrix(leftView(rig)), projectionMatrix(rightView(rig))}, {l, rr});
      const double dltCost = (projectPixel(leftView(rig), dlt) - l).squaredNorm() +
                             (projectPixel(rightView(rig), dlt) - rr).squaredNorm();
      EXPECT_LE(t.rmsReprojection * t.rmsReprojection * 4, dltCost + 1e-9);
    }
  }
  std::printf("refined vs Hartley-Sturm + DLT: worst relative difference %.3g\n", worst);
  EXPECT_LT(worst, 1e-7);
}

// Section 6: the error of the refined point against image noise matches the
// first-order covariance sigma^2 (J^T J)^-1, at several noise levels, for
// an ordinary rig and a three-view set-up.
TEST(StereoTriangulation, ErrorMatchesFirstOrderCovariance) {
  std::mt19937 rng(23);
  const StereoRig rig = randomRig(rng);
  View third = rightView(rig);
  third.pose = eval::lookAt(Eigen::Vector3d(60, -150, 50), Eigen::Vector3d(0, 0, 800));
  const std::vector<std::vector<View>> setups{{leftView(rig), rightView(rig)},
                                              {leftView(rig), rightView(rig), third}};
  const Eigen::Vector3d X(30, -40, 800);
  const int samples = 3000;
  for (std::size_t s = 0; s < setups.size(); ++s) {
    const auto& views = setups[s];
    std::vector<Eigen::Vector2d> clean;
    for (const auto& v : views) clean.push_back(projectPixel(v, X));
    for (double sigma : {0.1, 0.5, 1.0, 2.0}) {
      const Eigen::Matrix3d cov = triangulationCovariance(views, X, sigma);
      const Eigen::Matrix3d info = cov.inverse();
      std::normal_distribution<double> noise(0, sigma);
      double sq = 0, maha = 0;
      for (int k = 0; k < samples; ++k) {
        std::vector<Eigen::Vector2d> uv = clean;
        for (auto& p : uv) p += Eigen::Vector2d(noise(rng), noise(rng));
        const Eigen::Vector3d e = triangulate(views, uv).X - X;
        sq += e.squaredNorm();
        maha += e.dot(info * e);
      }
      const double rms = std::sqrt(sq / samples), predicted = std::sqrt(cov.trace());
      std::printf(
          "%zu views, sigma %.1f px: RMS 3-D error %.4f mm, first-order prediction %.4f mm, mean "
          "Mahalanobis^2 "
          "%.3f (expect 3)\n",
          views.size(), sigma, rms, predicted, maha / samples);
      // 3000 samples: the RMS is known to ~1.5 %, the Mahalanobis mean to ~3 %.
      EXPECT_NEAR(rms / predicted, 1.0, 0.06) << "sigma " << sigma;
      EXPECT_NEAR(maha / samples, 3.0, 0.25) << "sigma " << sigma;
    }
  }
}

TEST(StereoTriangulation, ParallelRaysAreDegenerate) {
  StereoRig rig;
  rig.left.K << 700, 0, 320, 0, 700, 240, 0, 0, 1;
  rig.right.K = rig.left.K;
  rig.rightFromLeft.t = Eigen::Vector3d(-100, 0, 0);
  updateEpipolar(rig);
  // The same pixel in both rectified views: rays parallel, point at infinity.
  try {
    triangulate(rig, {300, 200}, {300, 200});
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::InvalidArgument);
    EXPECT_NE(std::string(e.what()).find("parallel"), std::string::npos) << e.what();
  }
  // The DLT on its own reports the point at infinity.
  try {
    triangulateDlt({projectionMatrix(leftView(rig)), projectionMatrix(rightView(rig))},
                   {{300, 200}, {300, 200}});
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("infinity"), std::string::npos) << e.what();
  }
  // Coincident centres.
  std::vector<View> same{leftView(rig), leftView(rig)};
  EXPECT_THROW(triangulate(same, {{300, 200}, {310, 200}}), Error);
  EXPECT_THROW(triangulationCovariance({leftView(rig), leftView(rig)}, Eigen::Vector3d(0, 0, 500), 1.0),
               Error);
}

TEST(StereoTriangulation, PointBehindACameraIsAnError) {
  StereoRig rig;
  rig.left.K << 700, 0, 320, 0, 700, 240, 0, 0, 1;
  rig.right.K = rig.left.K;
  rig.rightFromLeft.t = Eigen::Vector3d(-100, 0, 0);
  updateEpipolar(rig);
  // Disparity of the wrong sign: the rays meet behind both cameras.
  try {
    triangulate(rig, {300, 200}, {340, 200});
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::InvalidArgument);
    EXPECT_NE(std::string(e.what()).find("behind camera"), std::string::npos) << e.what();
  }
  TriangulationOptions lax;
  lax.requireInFront = false;
  const TriangulatedPoint t = triangulate(rig, {300, 200}, {340, 200}, lax);
  EXPECT_LT(t.X.z(), 0);
  EXPECT_FALSE(t.converged);
}

TEST(StereoTriangulation, MalformedInputIsAnError) {
  StereoRig rig;
  rig.left.K << 700, 0, 320, 0, 700, 240, 0, 0, 1;
  rig.right.K = rig.left.K;
  rig.rightFromLeft.t = Eigen::Vector3d(-100, 0, 0);
  EXPECT_THROW(triangulate(std::vector<View>{leftView(rig)}, {{1, 2}}), Error);
  EXPECT_THROW(triangulate({leftView(rig), rightView(rig)}, {{1, 2}}), Error);
  EXPECT_THROW(triangulate(rig, {std::nan(""), 2}, {1, 2}), Error);
  EXPECT_THROW(triangulateDlt({projectionMatrix(leftView(rig))}, {{1, 2}}), Error);
}
