// The double-precision projection and deprojection reference
// (strand_host/geometry/projection.hpp): agreement with cv::projectPoints,
// Jacobians against finite differences, Eq. 3.16 recovering known
// displacements, and its errors.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <opencv2/calib3d.hpp>

#include "stereo_device_fixtures.hpp"
#include "strand/error.hpp"

using namespace strand;
using namespace strand::geometry;
using strand::test::makeTestRig;
using strand::test::randomFrame;

namespace {

// cv::projectPoints of X (world = left frame) into view, with its
// d(pixel)/d(tvec) block, which is d(pixel)/d(Xc).
void cvProject(const View& view, const Eigen::Vector3d& X, Eigen::Vector2d* uv, Matrix23d* dXc) {
  cv::Mat R, rvec, tvec, K, D(1, 5, CV_64F), J;
  cv::eigen2cv(view.pose.R, R);
  cv::Rodrigues(R, rvec);
  cv::eigen2cv(view.pose.t, tvec);
  cv::eigen2cv(view.camera.K, K);
  for (int i = 0; i < 5; ++i) D.at<double>(0, i) = view.camera.distortion[i];
  std::vector<cv::Point3d> in{{X.x(), X.y(), X.z()}};
  std::vector<cv::Point2d> out;
  cv::projectPoints(in, rvec, tvec, K, D, out, J);
  *uv = Eigen::Vector2d(out[0].x, out[0].y);
  for (int r = 0; r < 2; ++r) {
    for (int c = 0; c < 3; ++c) (*dXc)(r, c) = J.at<double>(r, 3 + c);
  }
}

Eigen::Vector2d pixelOf(const View& v, const Eigen::Vector3d& X) {
  return projectPixel(v, X);
}

}  // namespace

TEST(ProjectionHost, MatchesCvProjectPoints) {
  const StereoRig rig = makeTestRig(false);
  std::mt19937 rng(7);
  double worstPx = 0, worstJ = 0;
  for (int i = 0; i < 300; ++i) {
    const CurveFrame f = randomFrame(rng);
    const StereoFrameProjection p = projectStereo(rig, f);
    for (int v = 0; v < 2; ++v) {
      const View view = v == 0 ? leftView(rig) : rightView(rig);
      const FrameProjection& fp = v == 0 ? p.left : p.right;
      Eigen::Vector2d uv;
      Matrix23d dXc;
      cvProject(view, f.point, &uv, &dXc);
      worstPx = std::max(worstPx, (uv - fp.pixel).norm());
      // d/dX = d/dXc R.
      worstJ = std::max(worstJ, (dXc * view.pose.R - fp.jacobian).norm() / dXc.norm());
    }
  }
  EXPECT_LE(worstPx, 1e-9);
  EXPECT_LE(worstJ, 1e-9);
}

TEST(ProjectionHost, JacobianAndBasisMatchFiniteDifferences) {
  StereoRig rig = makeTestRig(false);
  // A skewed K and a mirrored (det -1) right camera as well.
  rig.left.K(0, 1) = 1.5;
  Pose mirrored = rig.rightFromLeft;
  mirrored.R.row(0) = -mirrored.R.row(0);
  const View views[3] = {leftView(rig), rightView(rig), View{rig.right, mirrored}};
  std::mt19937 rng(11);
  const double h = 1e-3;  // mm; central differences err O(h^2)
  double worstJ = 0, worstBasis = 0;
  for (int i = 0; i < 100; ++i) {
    const CurveFrame f = randomFrame(rng);
    for (const View& view : views) {
      if (!tryProjectFrame(view, f)) continue;  // the mirrored camera sees only some points
      const FrameProjection p = projectFrame(view, f);
      Matrix23d fd;
      for (int k = 0; k < 3; ++k) {
        const Eigen::Vector3d e = Eigen::Vector3d::Unit(k) * h;
        fd.col(k) = (pixelOf(view, f.point + e) - pixelOf(view, f.point - e)) / (2 * h);
      }
      worstJ = std::max(worstJ, (fd - p.jacobian).norm() / p.jacobian.norm());
      const Eigen::Vector3d dirs[3] = {f.tangent, f.normal, f.binormal};
      const Eigen::Vector2d got[3] = {p.tangent, p.normal, p.binormal};
      for (int k = 0; k < 3; ++k) {
        const Eigen::Vector2d d =
            (pixelOf(view, f.point + h * dirs[k]) - pixelOf(view, f.point - h * dirs[k])) / (2 * h);
        worstBasis = std::max(worstBasis, (d - got[k]).norm() / p.jacobian.norm());
      }
    }
  }
  EXPECT_LE(worstJ, 1e-7);
  EXPECT_LE(worstBasis, 1e-7);
}

TEST(ProjectionHost, DeprojectionRecoversLinearDisplacementExactly) {
  const StereoRig rig = makeTestRig(false);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> c(-2.0, 2.0);
  double worst = 0, worstRes = 0;
  for (int i = 0; i < 200; ++i) {
    const CurveFrame f = randomFrame(rng);
    const StereoFrameProjection p = projectStereo(rig, f);
    const Eigen::Vector3d coef(c(rng), c(rng), c(rng));
    const Eigen::Vector3d dp = coef.x() * f.tangent + coef.y() * f.normal + coef.z() * f.binormal;
    const Deprojection d = deproject(p, f, p.left.jacobian * dp, p.right.jacobian * dp);
    worst = std::max(worst, (d.displacement - dp).norm() / dp.norm());
    worst = std::max(worst, (d.coefficients - coef).norm() / coef.norm());
    worstRes = std::max(worstRes, d.residual);
    EXPECT_GT(d.conditionNumber, 1.0);
  }
  EXPECT_LE(worst, 1e-10);
  EXPECT_LE(worstRes, 1e-9);
}

TEST(ProjectionHost, DeprojectionOfTrueMotionIsFirstOrderExact) {
  // Image displacements of a real 3-D move dp are J dp + O(|dp|^2): the
  // recovered move converges quadratically.
  const StereoRig rig = makeTestRig(false);
  std::mt19937 rng(5);
  for (int i = 0; i < 20; ++i) {
    const CurveFrame f = randomFrame(rng);
    const Eigen::Vector3d dir = (0.3 * f.tangent + 0.8 * f.normal - 0.5 * f.binormal).normalized();
    double err[2];
    for (int s = 0; s < 2; ++s) {
      const Eigen::Vector3d dp = dir * (s == 0 ? 0.2 : 0.1);
      const Eigen::Vector2d dl = pixelOf(leftView(rig), f.point + dp) - pixelOf(leftView(rig), f.point);
      const Eigen::Vector2d dr = pixelOf(rightView(rig), f.point + dp) - pixelOf(rightView(rig), f.point);
      err[s] = (deproject(rig, f, dl, dr).displacement - dp).norm();
    }
    EXPECT_LE(err[0], 1e-3 * 0.2) << i;  // under 0.1 % of a 0.2 mm move
    EXPECT_GT(err[0] / err[1], 3.0) << i;
    EXPECT_LT(err[0] / err[1], 5.0) << i;
  }
}

TEST(ProjectionHost, DeprojectionWithNoiseIsTheLeastSquaresSolution) {
  const StereoRig rig = makeTestRig(false);
  std::mt19937 rng(9);
  std::normal_distribution<double> noise(0.0, 0.3);
  const CurveFrame f = randomFrame(rng);
  const StereoFrameProjection p = projectStereo(rig, f);
  const Eigen::Matrix<double, 4, 3> A = deprojectionSystem(p);
  const Eigen::Vector3d truth(0.4, -1.1, 0.7);
  const Eigen::Vector4d clean = A * truth;
  const Eigen::Matrix3d cov = (A.transpose() * A).inverse();  // per unit noise variance
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  const int trials = 4000;
  for (int t = 0; t < trials; ++t) {
    Eigen::Vector4d d = clean;
    for (int k = 0; k < 4; ++k) d(k) += noise(rng);
    const Deprojection r = deproject(p, f, d.head<2>(), d.tail<2>());
    // Normal equations: the residual is orthogonal to the columns of A.
    const Eigen::Vector4d res = A * r.coefficients - d;
    ASSERT_LE((A.transpose() * res).norm(), 1e-10 * A.norm() * d.norm());
    ASSERT_NEAR(r.residual, res.norm(), 1e-12);
    if (t == 0) {
      // Any other coefficients fit worse.
      for (int k = 0; k < 3; ++k) {
        const Eigen::Vector3d other = r.coefficients + 1e-3 * Eigen::Vector3d::Unit(k);
        EXPECT_GT((A * other - d).norm(), r.residual);
      }
    }
    const Eigen::Vector3d e = r.coefficients - truth;
    mean += e;
    scatter += e * e.transpose();
  }
  mean /= trials;
  scatter /= trials;
  // Unbiased, with covariance sigma^2 (A^T A)^-1 (Gauss-Markov).
  for (int k = 0; k < 3; ++k) {
    EXPECT_LE(std::abs(mean(k)), 4.0 * 0.3 * std::sqrt(cov(k, k) / trials)) << k;
    EXPECT_NEAR(scatter(k, k) / (0.09 * cov(k, k)), 1.0, 0.12) << k;
  }
}

TEST(ProjectionHost, PointsBehindACameraAreReported) {
  const StereoRig rig = makeTestRig(false);
  CurveFrame f;
  f.point = Eigen::Vector3d(10, 5, -200);
  EXPECT_FALSE(tryProjectFrame(leftView(rig), f).has_value());
  try {
    projectStereo(rig, f);
    FAIL() << "no error for a point behind the left camera";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::InvalidArgument);
    EXPECT_NE(std::string(e.what()).find("behind the camera"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("left view"), std::string::npos) << e.what();
  }
  // In front of the left camera only: the right camera looks back at it.
  StereoRig facing = rig;
  facing.rightFromLeft.R = Eigen::AngleAxisd(3.14159265358979, Eigen::Vector3d::UnitY()).toRotationMatrix();
  facing.rightFromLeft.t = Eigen::Vector3d(0, 0, 1000);
  std::vector<CurveFrame> frames(3);
  frames[0].point = Eigen::Vector3d(0, 0, 300);
  frames[1].point = Eigen::Vector3d(0, 0, 500);
  frames[2].point = Eigen::Vector3d(0, 0, 1200);  // behind the right camera
  try {
    projectStereo(facing, frames);
    FAIL() << "no error for a point behind the right camera";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("sample 2, right view"), std::string::npos) << e.what();
  }
  f.point = Eigen::Vector3d(0, std::nan(""), 100);
  EXPECT_THROW(projectFrame(leftView(rig), f), Error);
  EXPECT_THROW(deproject(rig, f, Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero()), Error);
}

TEST(ProjectionHost, RankDeficientDeprojectionThrows) {
  // Right camera 100 mm ahead of the left: a point on the common optical
  // axis lies on the baseline, and both views see its depth change as nothing.
  StereoRig rig = makeTestRig(false);
  rig.right = rig.left;
  rig.rightFromLeft.R.setIdentity();
  rig.rightFromLeft.t = Eigen::Vector3d(0, 0, -100);
  CurveFrame f;
  f.point = Eigen::Vector3d(0, 0, 400);
  try {
    deproject(rig, f, Eigen::Vector2d(1, 0), Eigen::Vector2d(1, 0));
    FAIL() << "no error for a point on the baseline";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("rank-deficient"), std::string::npos) << e.what();
  }
  // A degenerate frame (t = n) is rank-deficient anywhere.
  const StereoRig good = makeTestRig(false);
  CurveFrame g;
  g.point = Eigen::Vector3d(10, 0, 300);
  g.normal = g.tangent;
  EXPECT_THROW(deproject(good, g, Eigen::Vector2d(1, 0), Eigen::Vector2d(1, 0)), Error);
  g.normal = Eigen::Vector3d::UnitY();
  EXPECT_THROW(deproject(good, g, Eigen::Vector2d(std::nan(""), 0), Eigen::Vector2d(1, 0)), Error);
  EXPECT_NO_THROW(deproject(good, g, Eigen::Vector2d(1, 0), Eigen::Vector2d(1, 0)));
}

TEST(ProjectionHost, DeviceParameterConversionChecksTheRig) {
  StereoRig rig = makeTestRig(true);
  const ProjectionParams p = toProjectionParams(rig);
  EXPECT_DOUBLE_EQ(p.left.fx, 800);
  EXPECT_DOUBLE_EQ(p.right.translation[0], -60.0);
  EXPECT_NO_THROW(toReprojectParams(rig));
  StereoRig bad = rig;
  bad.left.K(0, 0) = 0;
  EXPECT_THROW(toProjectionParams(bad), Error);
  bad = rig;
  bad.rightFromLeft.R(0, 0) = 2;
  EXPECT_THROW(toProjectionParams(bad), Error);
  EXPECT_THROW(toReprojectParams(makeTestRig(false)), Error);  // Q unset
}
