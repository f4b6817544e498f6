// The reproject stage (disparity -> 3-D with Q) on every backend: against
// cv::reprojectImageTo3D, recovering known points of a rectified rig, the
// validity flag, and bad Q.
#include <gtest/gtest.h>

#include <opencv2/calib3d.hpp>

#include "stereo_device_fixtures.hpp"
#include "strand/error.hpp"
#include "strand/eval/tolerances.hpp"
#include "strand/reproject.hpp"
#include "support/test_support.hpp"

using namespace strand;
using namespace strand::test;

namespace {

constexpr int kW = 96, kH = 64;

Image testDisparity() {
  Image d(kW, kH, 1);
  std::mt19937 rng(12);
  std::uniform_real_distribution<float> u(4.0f, 80.0f);
  for (std::size_t i = 0; i < d.pixelCount(); ++i) d.data()[i] = u(rng);
  for (std::size_t i = 0; i < d.pixelCount(); i += 13) d.data()[i] = -1.0f;  // StereoBM's "missing"
  return d;
}

}  // namespace

TEST(Reproject, MatchesCvReprojectImageTo3D) {
  const geometry::StereoRig rig = makeTestRig(true);
  const ReprojectParams params = geometry::toReprojectParams(rig);
  const Image disp = testDisparity();
  cv::Mat dm(kH, kW, CV_32F, const_cast<float*>(disp.data())), ref, Q;
  cv::eigen2cv(rig.Q, Q);
  cv::reprojectImageTo3D(dm, ref, Q, false, CV_32F);
  std::map<std::string, Image> cpuOut;
  for (BackendKind kind : availableBackends()) {
    std::string why;
    auto backend = makeBackend(kind, &why);
    ASSERT_TRUE(backend) << why;
    const auto out =
        runStage(*backend, makeReprojectStage(params), {{"disparity", disp}}, {"xyz", "xyz_valid"});
    const Image& xyz = out.at("xyz");
    const Image& valid = out.at("xyz_valid");
    double worst = 0;
    int missing = 0;
    for (int y = 0; y < kH; ++y) {
      for (int x = 0; x < kW; ++x) {
        const float d = disp.at(x, y);
        if (d < 0) {
          ++missing;
          EXPECT_EQ(valid.at(x, y), 0.0f);
          EXPECT_EQ(xyz.at(x, y, 2), 0.0f);
          continue;
        }
        ASSERT_EQ(valid.at(x, y), 1.0f) << x << "," << y;
        const cv::Vec3f r = ref.at<cv::Vec3f>(y, x);
        const Eigen::Vector3d want(r[0], r[1], r[2]);
        const Eigen::Vector3d got(xyz.at(x, y, 0), xyz.at(x, y, 1), xyz.at(x, y, 2));
        worst = std::max(worst, (got - want).norm() / want.norm());
      }
    }
    EXPECT_EQ(missing, static_cast<int>((disp.pixelCount() + 12) / 13));
    EXPECT_LE(worst, 2e-6) << toString(kind);  // float32 vs OpenCV's double arithmetic
    std::printf("[ info ] %s reproject vs cv::reprojectImageTo3D: %.2e relative\n", toString(kind), worst);
    if (kind == BackendKind::Cpu) {
      cpuOut = out;
      continue;
    }
    EXPECT_LE(maxAbsDiff(xyz, cpuOut.at("xyz")), eval::tolerance::kReproject * maxAbs(cpuOut.at("xyz")))
        << toString(kind);
    EXPECT_EQ(maxAbsDiff(valid, cpuOut.at("xyz_valid")), 0.0f) << toString(kind);
  }
}

TEST(Reproject, RecoversKnownPointsOfARectifiedRig) {
  // Project points through P1, P2 (rectified, undistorted); the disparity at
  // the left pixel reprojects to the point in the rectified left frame.
  const geometry::StereoRig rig = makeTestRig(true);
  std::mt19937 rng(6);
  std::uniform_real_distribution<double> uz(300.0, 900.0), uxy(-0.3, 0.3);
  Image disp(kW, kH, 1, -1.0f);
  std::map<int, Eigen::Vector3d> truth;  // by pixel index: a revisited pixel keeps its last point
  for (int k = 0; k < 200; ++k) {
    // Pick the pixel first (an integer position), then its depth.
    const int x = static_cast<int>(rng() % kW), y = static_cast<int>(rng() % kH);
    const double z = uz(rng);
    const double f = rig.P1(0, 0), cx = rig.P1(0, 2), cy = rig.P1(1, 2);
    const Eigen::Vector3d X((x - cx) * z / f, (y - cy) * z / rig.P1(1, 1), z);
    const Eigen::Vector3d pr = rig.P2 * X.homogeneous();
    disp.at(x, y) = static_cast<float>(x - pr.x() / pr.z());
    truth[y * kW + x] = X;
  }
  const ReprojectParams params = geometry::toReprojectParams(rig);
  for (BackendKind kind : availableBackends()) {
    std::string why;
    auto backend = makeBackend(kind, &why);
    ASSERT_TRUE(backend) << why;
    const auto out =
        runStage(*backend, makeReprojectStage(params), {{"disparity", disp}}, {"xyz", "xyz_valid"});
    double worst = 0;
    for (const auto& [i, X] : truth) {
      ASSERT_EQ(out.at("xyz_valid").data()[i], 1.0f);
      const Image& xyz = out.at("xyz");
      const Eigen::Vector3d got(xyz.data()[3 * i], xyz.data()[3 * i + 1], xyz.data()[3 * i + 2]);
      worst = std::max(worst, (got - X).norm() / X.norm());
    }
    // float32 disparities and arithmetic: about 1e-7 relative.
    EXPECT_LE(worst, 2e-6) << toString(kind);
    std::printf("[ info ] %s reproject of known points: %.2e relative\n", toString(kind), worst);
  }
}

TEST(Reproject, MissingAndDegenerateDisparitiesAreFlagged) {
  const geometry::StereoRig rig = makeTestRig(true);
  ReprojectParams params = geometry::toReprojectParams(rig, 2.0f);
  Image disp(4, 1, 1);
  disp.data()[0] = 10.0f;
  disp.data()[1] = 1.5f;  // below minDisparity
  disp.data()[2] = 0.0f;  // W = 0 for a zero-disparity Q: a point at infinity
  disp.data()[3] = 2.0f;  // exactly minDisparity: valid
  params.minDisparity = 2.0f;
  ReprojectParams zeroW = params;
  zeroW.minDisparity = -1.0f;
  for (BackendKind kind : availableBackends()) {
    std::string why;
    auto backend = makeBackend(kind, &why);
    ASSERT_TRUE(backend) << why;
    auto out = runStage(*backend, makeReprojectStage(params), {{"disparity", disp}}, {"xyz_valid"});
    const float* v = out.at("xyz_valid").data();
    EXPECT_EQ(v[0], 1.0f) << toString(kind);
    EXPECT_EQ(v[1], 0.0f) << toString(kind);
    EXPECT_EQ(v[2], 0.0f) << toString(kind);
    EXPECT_EQ(v[3], 1.0f) << toString(kind);
    out = runStage(*backend, makeReprojectStage(zeroW), {{"disparity", disp}}, {"xyz", "xyz_valid"});
    EXPECT_EQ(out.at("xyz_valid").data()[1], 1.0f) << toString(kind);
    EXPECT_EQ(out.at("xyz_valid").data()[2], 0.0f) << toString(kind);  // W == 0
    EXPECT_EQ(out.at("xyz").data()[8], 0.0f) << toString(kind);
  }
}

TEST(Reproject, BadQIsRejected) {
  const geometry::StereoRig rig = makeTestRig(true);
  const ReprojectParams good = geometry::toReprojectParams(rig);
  EXPECT_NO_THROW(makeReprojectStage(good));
  ReprojectParams p;  // all zeros
  EXPECT_THROW(makeReprojectStage(p), Error);
  p = good;
  p.q[5] = std::nan("");
  EXPECT_THROW(makeReprojectStage(p), Error);
  p = good;
  p.q[14] = 0.0;  // W independent of disparity
  try {
    makeReprojectStage(p);
    FAIL() << "no error for Q(3,2) = 0";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("Q(3,2)"), std::string::npos) << e.what();
  }
  p = good;
  for (int j = 0; j < 4; ++j) p.q[4 + j] = p.q[j];  // two equal rows: singular
  EXPECT_THROW(makeReprojectStage(p), Error);
  p = good;
  p.minDisparity = INFINITY;
  EXPECT_THROW(makeReprojectStage(p), Error);
  // Non-finite disparities are rejected at submit: mark missing ones below minDisparity.
  auto backend = makeBackend(BackendKind::Cpu, nullptr);
  Image disp(8, 2, 1, 5.0f);
  disp.data()[3] = std::nanf("");
  EXPECT_THROW(runStage(*backend, makeReprojectStage(good), {{"disparity", disp}}, {"xyz"}), Error);
  EXPECT_THROW(runStage(*backend, makeReprojectStage(good), {{"disparity", Image(8, 2, 2)}}, {"xyz"}), Error);
}
