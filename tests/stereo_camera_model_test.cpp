// The camera model: distortion and its inverse, projection Jacobians against
// finite differences, noise-free round trips through random rigs, E and F.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <random>

#include "strand/error.hpp"
#include "strand/eval/synthetic_target.hpp"
#include "strand/geometry/camera_model.hpp"
#include "strand/geometry/triangulation.hpp"

using namespace strand;
using namespace strand::geometry;

namespace {

Intrinsics randomCamera(std::mt19937& rng, bool distorted) {
  std::uniform_real_distribution<double> f(500, 1500), c(-30, 30), k(-0.2, 0.2), p(-0.002, 0.002);
  Intrinsics cam;
  cam.width = 640;
  cam.height = 480;
  const double fx = f(rng);
  cam.K << fx, 0, 320 + c(rng), 0, fx * (1 + 0.01 * k(rng)), 240 + c(rng), 0, 0, 1;
  if (distorted) cam.distortion = {k(rng), 0.5 * k(rng), p(rng), p(rng), 0.1 * k(rng)};
  return cam;
}

// A random rig: the right camera 60-200 mm to the side, turned in by a few
// degrees towards a point about 800 mm ahead.
StereoRig randomRig(std::mt19937& rng, bool distorted) {
  std::uniform_real_distribution<double> b(60, 200), u(-1, 1);
  StereoRig rig;
  rig.left = randomCamera(rng, distorted);
  rig.right = randomCamera(rng, distorted);
  const Eigen::Vector3d centre(b(rng), 10 * u(rng), 10 * u(rng));
  const Pose p = eval::lookAt(centre, Eigen::Vector3d(20 * u(rng), 20 * u(rng), 800),
                              Eigen::Vector3d(0.05 * u(rng), 1, 0));
  rig.rightFromLeft = p;
  updateEpipolar(rig);
  return rig;
}

Eigen::Vector3d randomPointInView(std::mt19937& rng) {
  std::uniform_real_distribution<double> xy(-150, 150), z(500, 1200);
  return {xy(rng), xy(rng), z(rng)};
}

}  // namespace

TEST(StereoCameraModel, DistortionJacobianMatchesFiniteDifferences) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  for (int trial = 0; trial < 50; ++trial) {
    const Intrinsics cam = randomCamera(rng, true);
    const Eigen::Vector2d xy(u(rng), u(rng));
    Eigen::Matrix2d J;
    distortNormalized(cam.distortion, xy, &J);
    const double h = 1e-7;
    for (int k = 0; k < 2; ++k) {
      Eigen::Vector2d e = Eigen::Vector2d::Zero();
      e(k) = h;
      const Eigen::Vector2d fd =
          (distortNormalized(cam.distortion, xy + e) - distortNormalized(cam.distortion, xy - e)) / (2 * h);
      EXPECT_LT((fd - J.col(k)).norm(), 1e-7) << "column " << k;
    }
  }
}

TEST(StereoCameraModel, UndistortInvertsDistortion) {
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> u(-0.6, 0.6);
  double worst = 0;
  for (int trial = 0; trial < 500; ++trial) {
    const Intrinsics cam = randomCamera(rng, true);
    const Eigen::Vector2d xy(u(rng), u(rng));
    const Eigen::Vector2d back = undistortNormalized(cam.distortion, distortNormalized(cam.distortion, xy));
    worst = std::max(worst, (back - xy).norm());
  }
  EXPECT_LT(worst, 1e-12);
}

TEST(StereoCameraModel, UndistortMatchesOpenCv) {
  std::mt19937 rng(3);
  const Intrinsics cam = randomCamera(rng, true);
  cv::Mat K, D(1, 5, CV_64F, const_cast<double*>(cam.distortion.data()));
  cv::eigen2cv(cam.K, K);
  std::vector<cv::Point2d> px, und;
  for (int v = 20; v < 480; v += 90)
    for (int u = 20; u < 640; u += 120) px.emplace_back(u, v);
  // OpenCV's fixed-point iteration needs many rounds to reach our precision.
  cv::undistortPoints(px, und, K, D, cv::noArray(), cv::noArray(),
                      cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 500, 1e-15));
  for (std::size_t i = 0; i < px.size(); ++i) {
    const Eigen::Vector2d ours = pixelToNormalized(cam, {px[i].x, px[i].y});
    EXPECT_NEAR(ours.x(), und[i].x, 1e-9);
    EXPECT_NEAR(ours.y(), und[i].y, 1e-9);
  }
}

TEST(StereoCameraModel, ProjectionMatchesOpenCvProjectPoints) {
  std::mt19937 rng(4);
  const StereoRig rig = randomRig(rng, true);
  const View v = rightView(rig);
  std::vector<cv::Point3d> pts;
  std::vector<Eigen::Vector3d> X;
  for (int i = 0; i < 50; ++i) {
    X.push_back(randomPointInView(rng));
    pts.emplace_back(X.back().x(), X.back().y(), X.back().z());
  }
  cv::Mat K, D(1, 5, CV_64F, const_cast<double*>(v.camera.distortion.data())), R, rvec, tvec;
  cv::eigen2cv(v.camera.K, K);
  cv::eigen2cv(v.pose.R, R);
  cv::Rodrigues(R, rvec);
  cv::eigen2cv(v.pose.t, tvec);
  std::vector<cv::Point2d> uv;
  cv::projectPoints(pts, rvec, tvec, K, D, uv);
  for (std::size_t i = 0; i < X.size(); ++i) {
    const Eigen::Vector2d ours = projectPixel(v, X[i]);
    EXPECT_NEAR(ours.x(), uv[i].x, 1e-8);
    EXPECT_NEAR(ours.y(), uv[i].y, 1e-8);
  }
}

TEST(StereoCameraModel, ProjectionJacobianMatchesFiniteDifferences) {
  std::mt19937 rng(5);
  for (int trial = 0; trial < 30; ++trial) {
    StereoRig rig = randomRig(rng, true);
    View v = rightView(rig);
    // Every third view is a reflection (a mirror's virtual camera).
    if (trial % 3 == 0) v.pose.R = v.pose.R * Eigen::Vector3d(-1, 1, 1).asDiagonal();
    const Eigen::Vector3d X = randomPointInView(rng);
    if (depthInView(v, X) <= 0) continue;
    Matrix23d J;
    projectPixel(v, X, &J);
    for (int k = 0; k < 3; ++k) {
      Eigen::Vector3d e = Eigen::Vector3d::Zero();
      e(k) = 1e-4;
      const Eigen::Vector2d fd = (projectPixel(v, X + e) - projectPixel(v, X - e)) / 2e-4;
      EXPECT_LT((fd - J.col(k)).norm(), 1e-6 * (1 + J.col(k).norm())) << "trial " << trial << " column " << k;
    }
  }
}

// Section 6: noise-free reprojection round trips within 1e-6 px.
TEST(StereoCameraModel, NoiseFreeRoundTripsWithinMicroPixel) {
  std::mt19937 rng(6);
  double worstPx = 0, worstRel = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const StereoRig rig = randomRig(rng, trial % 2 == 0);
    const Eigen::Vector3d X = randomPointInView(rng);
    const Eigen::Vector2d l = projectPixel(leftView(rig), X), r = projectPixel(rightView(rig), X);
    const TriangulatedPoint t = triangulate(rig, l, r);
    worstPx = std::max({worstPx, (projectPixel(leftView(rig), t.X) - l).norm(),
                        (projectPixel(rightView(rig), t.X) - r).norm()});
    worstRel = std::max(worstRel, (t.X - X).norm() / X.norm());
    // Pixel -> ray -> pixel on its own.
    const Eigen::Vector3d ray = pixelRay(rightView(rig), r);
    const Eigen::Vector2d back = projectPixel(rightView(rig), viewCentre(rightView(rig)) + 1000 * ray);
    worstPx = std::max(worstPx, (back - r).norm());
  }
  std::printf("noise-free round trip: worst reprojection %.3g px, worst relative 3-D error %.3g\n", worstPx,
              worstRel);
  EXPECT_LE(worstPx, 1e-6);
  EXPECT_LE(worstRel, 1e-9);
}

TEST(StereoCameraModel, FundamentalMatrixHoldsForProjectedPoints) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 20; ++trial) {
    const StereoRig rig = randomRig(rng, false);
    for (int i = 0; i < 10; ++i) {
      const Eigen::Vector3d X = randomPointInView(rng);
      const Eigen::Vector3d xl = projectPixel(leftView(rig), X).homogeneous();
      const Eigen::Vector3d xr = projectPixel(rightView(rig), X).homogeneous();
      EXPECT_NEAR(xr.dot(rig.F * xl) / (xr.norm() * xl.norm()), 0.0, 1e-12);
      const Eigen::Vector3d nl = rig.left.K.inverse() * xl, nr = rig.right.K.inverse() * xr;
      EXPECT_NEAR(nr.dot(rig.E * nl), 0.0, 1e-9 * rig.E.norm() * nl.norm() * nr.norm());
    }
  }
}

TEST(StereoCameraModel, PointBehindCameraIsAnError) {
  const View v{Intrinsics{}, Pose{}};
  try {
    projectPixel(v, Eigen::Vector3d(0, 0, -1));
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::InvalidArgument);
    EXPECT_NE(std::string(e.what()).find("behind the camera"), std::string::npos) << e.what();
  }
  EXPECT_THROW(projectPixel(v, Eigen::Vector3d(0, 0, 0)), Error);
  EXPECT_THROW(projectPixel(v, Eigen::Vector3d(0, std::nan(""), 1)), Error);
  Eigen::Vector2d uv;
  EXPECT_FALSE(tryProjectPixel(v, Eigen::Vector3d(1, 2, -3), &uv));
}

TEST(StereoCameraModel, SingularOrInvalidCalibrationIsAnError) {
  Intrinsics cam;
  cam.K << 0, 0, 320, 0, 500, 240, 0, 0, 1;  // fx = 0: singular
  EXPECT_THROW(validateIntrinsics(cam, "test"), Error);
  cam.K(0, 0) = 500;
  cam.K(2, 2) = 2;
  EXPECT_THROW(validateIntrinsics(cam, "test"), Error);
  cam.K(2, 2) = 1;
  validateIntrinsics(cam, "test");
  cam.distortion[0] = std::numeric_limits<double>::infinity();
  EXPECT_THROW(validateIntrinsics(cam, "test"), Error);

  StereoRig rig;
  rig.left.K = rig.right.K = Eigen::Vector3d(500, 500, 1).asDiagonal();
  rig.rightFromLeft.t = Eigen::Vector3d::Zero();
  EXPECT_THROW(validateRig(rig), Error);  // zero baseline
  EXPECT_THROW(fundamentalMatrix(rig.left, rig.right, rig.rightFromLeft), Error);
  rig.rightFromLeft.t = Eigen::Vector3d(100, 0, 0);
  rig.rightFromLeft.R(0, 0) = 1.1;  // not a rotation
  EXPECT_THROW(validateRig(rig), Error);
  rig.rightFromLeft.R = Eigen::Vector3d(-1, 1, 1).asDiagonal();  // a reflection
  EXPECT_THROW(validateRig(rig), Error);
  validatePose(rig.rightFromLeft, true, "mirror");  // allowed for a virtual camera
}

TEST(StereoCameraModel, UndistortionOutsideTheModelIsAnError) {
  // Strong barrel distortion folds back beyond r ~ 1: no inverse there.
  const std::array<double, 5> d{-0.6, 0, 0, 0, 0};
  EXPECT_THROW(undistortNormalized(d, Eigen::Vector2d(3, 3)), Error);
}
