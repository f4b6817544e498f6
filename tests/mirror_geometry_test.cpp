// Planar-mirror geometry (Eq. 4.1, 4.4): G, its derivatives against finite
// differences, the left-handed virtual camera, frame splitting and
// reconstruction through the real and the virtual camera.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <random>

#include "strand/error.hpp"
#include "strand/geometry/mirror.hpp"

using namespace strand;
using namespace strand::geometry;

namespace {

constexpr double kDeg = M_PI / 180;

Intrinsics thesisCamera() {
  // 50 mm lens on 5.86 um pixels, 1920x1080 (Jackson 2016 sec. 4.3).
  Intrinsics c;
  c.K << 8530, 0, 960, 0, 8530, 540, 0, 0, 1;
  c.width = 1920;
  c.height = 1080;
  return c;
}

}  // namespace

TEST(MirrorGeometry, NominalSetUpIsEq42) {
  MirrorParams x;
  x.theta = 0;
  x.phi = 45 * kDeg;
  x.r = 3000 * std::sqrt(2.0);  // mm
  Eigen::Matrix4d expected;
  expected << 0, 0, -1, 6000, 0, 1, 0, 0, -1, 0, 0, 6000, 0, 0, 0, 1;
  EXPECT_LT((mirrorTransform(x) - expected).norm(), 1e-9);
  EXPECT_LT((mirrorNormal(x) - Eigen::Vector3d(std::sqrt(0.5), 0, std::sqrt(0.5))).norm(), 1e-15);
}

TEST(MirrorGeometry, GIsAnInvolutionWithDeterminantMinusOne) {
  std::mt19937 rng(31);
  std::uniform_real_distribution<double> a(-M_PI, M_PI), e(-1.4, 1.4), r(10, 5000), u(-1000, 1000);
  for (int k = 0; k < 50; ++k) {
    const MirrorParams x{a(rng), e(rng), r(rng)};
    const Eigen::Matrix4d G = mirrorTransform(x);
    EXPECT_NEAR(G.determinant(), -1, 1e-9);
    EXPECT_LT((G * G - Eigen::Matrix4d::Identity()).norm(), 1e-9 * (1 + x.r));
    // Points on the plane stay; the camera centre maps to 2 d n.
    const Eigen::Vector3d n = mirrorNormal(x);
    Eigen::Vector3d onPlane = Eigen::Vector3d(u(rng), u(rng), u(rng));
    onPlane += (x.r - n.dot(onPlane)) * n;
    EXPECT_LT(((G * onPlane.homogeneous()).head<3>() - onPlane).norm(), 1e-9 * (1 + x.r));
    EXPECT_LT((G.col(3).head<3>() - 2 * x.r * n).norm(), 1e-9 * x.r);
    // (theta, phi, r) from the plane and back.
    const MirrorParams y = mirrorParamsFromPlane(-2 * n, -2 * x.r);
    EXPECT_LT((mirrorTransform(y) - G).norm(), 1e-9 * (1 + x.r));
  }
}

TEST(MirrorGeometry, DerivativesMatchFiniteDifferences) {
  std::mt19937 rng(32);
  std::uniform_real_distribution<double> a(-M_PI, M_PI), e(-1.3, 1.3), r(100, 5000);
  for (int k = 0; k < 30; ++k) {
    const MirrorParams x{a(rng), e(rng), r(rng)};
    std::array<Eigen::Matrix4d, 3> dG;
    mirrorTransform(x, &dG);
    Eigen::Matrix<double, 3, 2> dn;
    mirrorNormal(x, &dn);
    for (int p = 0; p < 3; ++p) {
      const double h = p == 2 ? 1e-3 : 1e-6;
      MirrorParams lo = x, hi = x;
      double* fl = p == 0 ? &lo.theta : p == 1 ? &lo.phi : &lo.r;
      double* fh = p == 0 ? &hi.theta : p == 1 ? &hi.phi : &hi.r;
      *fl -= h;
      *fh += h;
      const Eigen::Matrix4d fd = (mirrorTransform(hi) - mirrorTransform(lo)) / (2 * h);
      EXPECT_LT((fd - dG[std::size_t(p)]).norm(), 1e-6 * (1 + dG[std::size_t(p)].norm())) << "dG/dx" << p;
      if (p < 2) {
        const Eigen::Vector3d fdn = (mirrorNormal(hi) - mirrorNormal(lo)) / (2 * h);
        EXPECT_LT((fdn - dn.col(p)).norm(), 1e-8) << "dn/dx" << p;
      }
    }
  }
}

TEST(MirrorGeometry, MirroredProjectionJacobiansMatchFiniteDifferences) {
  const Intrinsics cam = thesisCamera();
  std::mt19937 rng(33);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int k = 0; k < 30; ++k) {
    const MirrorParams x{2 * kDeg * u(rng), (45 + 3 * u(rng)) * kDeg, 4243 * (1 + 0.05 * u(rng))};
    const Eigen::Vector3d X(-150 + 50 * u(rng), 50 * u(rng), 5700 + 50 * u(rng));
    Matrix23d dP, dX;
    projectMirrored(cam, x, X, &dP, &dX);
    for (int p = 0; p < 3; ++p) {
      const double h = p == 2 ? 1e-3 : 1e-7;
      MirrorParams lo = x, hi = x;
      (p == 0 ? lo.theta : p == 1 ? lo.phi : lo.r) -= h;
      (p == 0 ? hi.theta : p == 1 ? hi.phi : hi.r) += h;
      const Eigen::Vector2d fd = (projectMirrored(cam, hi, X) - projectMirrored(cam, lo, X)) / (2 * h);
      EXPECT_LT((fd - dP.col(p)).norm(), 1e-5 * (1 + dP.col(p).norm())) << "d uv / dx" << p;
    }
    for (int c = 0; c < 3; ++c) {
      Eigen::Vector3d e = Eigen::Vector3d::Zero();
      e(c) = 1e-3;
      const Eigen::Vector2d fd = (projectMirrored(cam, x, X + e) - projectMirrored(cam, x, X - e)) / 2e-3;
      EXPECT_LT((fd - dX.col(c)).norm(), 1e-6 * (1 + dX.col(c).norm())) << "d uv / dX" << c;
    }
  }
}

TEST(MirrorGeometry, VirtualCameraIsLeftHandedAndSeesTheMirrorImage) {
  const Intrinsics cam = thesisCamera();
  const MirrorParams x{0.01, 44 * kDeg, 4200};
  const View v = virtualView(cam, x);
  EXPECT_NEAR(v.pose.R.determinant(), -1, 1e-12);
  // Its x and z axes are flipped relative to the real camera's, y kept
  // (Fig. 4.1): for n in the x-z plane, R = I - 2 n n^T maps e_y to e_y.
  const View nominal = virtualView(cam, MirrorParams{0, 45 * kDeg, 4243});
  EXPECT_LT((nominal.pose.R.col(1) - Eigen::Vector3d::UnitY()).norm(), 1e-12);
  EXPECT_LT((nominal.pose.R * Eigen::Vector3d::UnitX() + Eigen::Vector3d::UnitZ()).norm(), 1e-12);
  // Centre at the camera's reflection.
  EXPECT_LT((viewCentre(v) - 2 * x.r * mirrorNormal(x)).norm(), 1e-9);
  const Eigen::Vector3d X(-150, 20, 5700);
  const Eigen::Matrix4d G = mirrorTransform(x);
  const Eigen::Vector2d direct = projectPixel(View{cam, Pose{}}, (G * X.homogeneous()).head<3>());
  EXPECT_LT((projectPixel(v, X) - direct).norm(), 1e-9);
  EXPECT_LT((projectMirrored(cam, x, X) - direct).norm(), 1e-9);
}

TEST(MirrorGeometry, ReconstructionRoundTripIsExact) {
  // Section 6: noise-free round trips through the real and virtual camera.
  const Intrinsics cam = thesisCamera();
  std::mt19937 rng(34);
  std::uniform_real_distribution<double> u(-1, 1);
  double worstPx = 0, worstMm = 0;
  for (int k = 0; k < 200; ++k) {
    const MirrorParams x{1 * kDeg * u(rng), (45 + 2 * u(rng)) * kDeg, 4243 * (1 + 0.03 * u(rng))};
    const Eigen::Vector3d X(-150 + 60 * u(rng), 60 * u(rng), 5700 + 60 * u(rng));
    const Eigen::Vector2d a = projectPixel(View{cam, Pose{}}, X), b = projectMirrored(cam, x, X);
    const TriangulatedPoint t = reconstructCatadioptric(cam, x, a, b);
    worstMm = std::max(worstMm, (t.X - X).norm());
    worstPx = std::max({worstPx, (projectPixel(View{cam, Pose{}}, t.X) - a).norm(),
                        (projectMirrored(cam, x, t.X) - b).norm()});
    // The two views are nearly orthogonal, as in the thesis.
    EXPECT_GT(t.rayAngle, 80 * kDeg);
  }
  std::printf("catadioptric round trip: worst %.3g px, worst 3-D error %.3g mm\n", worstPx, worstMm);
  EXPECT_LE(worstPx, 1e-6);
  EXPECT_LE(worstMm, 1e-6);
}

TEST(MirrorGeometry, SplitsAFrameIntoItsViews) {
  cv::Mat frame(40, 100, CV_8UC1);
  for (int v = 0; v < frame.rows; ++v)
    for (int u = 0; u < frame.cols; ++u) frame.at<unsigned char>(v, u) = static_cast<unsigned char>(u);
  const ViewRegions def = defaultRegions(frame.size());
  EXPECT_EQ(def.direct, cv::Rect(0, 0, 50, 40));
  EXPECT_EQ(def.mirror, cv::Rect(50, 0, 50, 40));
  EXPECT_EQ(defaultRegions(frame.size(), false).mirror, cv::Rect(0, 0, 50, 40));
  const ViewRegions custom{cv::Rect(5, 2, 30, 30), cv::Rect(60, 4, 35, 30)};
  const SplitFrame s = splitCatadioptric(frame, custom);
  EXPECT_EQ(s.direct.at<unsigned char>(0, 0), 5);
  EXPECT_EQ(s.mirror.at<unsigned char>(0, 0), 60);
  EXPECT_LT((mirrorToFrame(s, {3.25, 7}) - Eigen::Vector2d(63.25, 11)).norm(), 1e-12);
  EXPECT_LT((directToFrame(s, {3.25, 7}) - Eigen::Vector2d(8.25, 9)).norm(), 1e-12);
  // Flipped: column c of the flipped view is column (w - 1 - c) of the frame region.
  const SplitFrame f = splitCatadioptric(frame, custom, true);
  EXPECT_EQ(f.mirror.at<unsigned char>(0, 0), 94);
  EXPECT_LT((mirrorToFrame(f, {0, 0}) - Eigen::Vector2d(94, 4)).norm(), 1e-12);
  EXPECT_LT((mirrorToFrame(f, {2.5, 1}) - Eigen::Vector2d(91.5, 5)).norm(), 1e-12);
  // Bad regions.
  EXPECT_THROW(splitCatadioptric(frame, {cv::Rect(0, 0, 0, 10), def.mirror}), Error);
  EXPECT_THROW(splitCatadioptric(frame, {def.direct, cv::Rect(60, 0, 50, 40)}), Error);
  EXPECT_THROW(splitCatadioptric(frame, {cv::Rect(0, 0, 60, 40), def.mirror}), Error);
  EXPECT_THROW(splitCatadioptric(cv::Mat(), def), Error);
}

TEST(MirrorGeometry, BadMirrorInputIsAnError) {
  const Intrinsics cam = thesisCamera();
  EXPECT_THROW(mirrorParamsFromPlane(Eigen::Vector3d::Zero(), 1), Error);
  EXPECT_THROW(mirrorParamsFromPlane(Eigen::Vector3d::UnitZ(), 0), Error);
  EXPECT_THROW(mirrorParamsFromPlane(Eigen::Vector3d(std::nan(""), 0, 1), 1), Error);
  // A point behind the mirror has its image behind the camera.
  const MirrorParams x{0, 45 * kDeg, 4243};
  try {
    projectMirrored(cam, x, Eigen::Vector3d(8000, 0, 8000));
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("behind the camera"), std::string::npos) << e.what();
  }
  EXPECT_THROW(reconstructCatadioptric(cam, MirrorParams{0, 0.7, -1}, {900, 500}, {1300, 500}), Error);
}
