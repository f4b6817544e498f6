// The project and deproject device stages on every backend, against the
// double-precision host reference (strand/geometry/projection.hpp) and
// each other; validity flags for points behind a camera and rank-deficient
// systems; bad input.
#include <gtest/gtest.h>

#include <cmath>

#include "stereo_device_fixtures.hpp"
#include "strand/error.hpp"
#include "strand/eval/tolerances.hpp"
#include "strand/projection.hpp"
#include "support/test_support.hpp"

using namespace strand;
using namespace strand::geometry;
using namespace strand::test;

namespace {

constexpr int kW = 37, kH = 11;  // 407 samples: not a multiple of the 64-wide groups

// The frames as the device sees them (inputs rounded to float), so the
// comparison measures the device arithmetic alone.
CurveFrame asFloat(const CurveFrame& f) {
  CurveFrame g = f;
  for (Eigen::Vector3d* v : {&g.point, &g.tangent, &g.normal, &g.binormal}) {
    for (int k = 0; k < 3; ++k) (*v)(k) = static_cast<double>(static_cast<float>((*v)(k)));
  }
  return g;
}

std::vector<CurveFrame> testFrames(int behindEvery) {
  std::mt19937 rng(21);
  std::vector<CurveFrame> frames;
  for (int i = 0; i < kW * kH; ++i) {
    CurveFrame f = randomFrame(rng);
    if (behindEvery > 0 && i % behindEvery == 3) f.point.z() = -f.point.z();  // behind both cameras
    frames.push_back(asFloat(f));
  }
  return frames;
}

const std::vector<std::string> kProjectPorts = {
    "left_pixel",    "left_jacobian_u", "left_jacobian_v", "left_tangent",     "left_normal",
    "left_binormal", "left_valid",      "right_pixel",     "right_jacobian_u", "right_jacobian_v",
    "right_tangent", "right_normal",    "right_binormal",  "right_valid"};

Eigen::Vector2d at2(const Image& im, int i) {
  return {im.data()[2 * i], im.data()[2 * i + 1]};
}
Eigen::Vector3d at3(const Image& im, int i) {
  return {im.data()[3 * i], im.data()[3 * i + 1], im.data()[3 * i + 2]};
}

}  // namespace

TEST(ProjectionBackends, ProjectMatchesHostReference) {
  const StereoRig rig = makeTestRig(false);
  const std::vector<CurveFrame> frames = testFrames(17);
  const auto inputs = frameImages(frames, kW, kH);
  std::map<std::string, Image> cpuOut;
  for (BackendKind kind : availableBackends()) {
    std::string why;
    auto backend = makeBackend(kind, &why);
    ASSERT_TRUE(backend) << why;
    const auto out = runStage(*backend, makeProjectStage(toProjectionParams(rig)), inputs, kProjectPorts);
    double worstPx = 0, worstJ = 0, worstBasis = 0;
    int invalid = 0;
    for (int i = 0; i < kW * kH; ++i) {
      for (int v = 0; v < 2; ++v) {
        const std::string p = v == 0 ? "left_" : "right_";
        const std::optional<FrameProjection> ref =
            tryProjectFrame(v == 0 ? leftView(rig) : rightView(rig), frames[i]);
        const float valid = out.at(p + "valid").data()[i];
        ASSERT_EQ(valid, ref ? 1.0f : 0.0f) << toString(kind) << " sample " << i;
        if (!ref) {
          ++invalid;
          EXPECT_EQ(at2(out.at(p + "pixel"), i), Eigen::Vector2d::Zero());
          EXPECT_EQ(at3(out.at(p + "jacobian_u"), i), Eigen::Vector3d::Zero());
          continue;
        }
        worstPx = std::max(worstPx, (at2(out.at(p + "pixel"), i) - ref->pixel).norm());
        Matrix23d J;
        J.row(0) = at3(out.at(p + "jacobian_u"), i).transpose();
        J.row(1) = at3(out.at(p + "jacobian_v"), i).transpose();
        const double scale = ref->jacobian.norm();
        worstJ = std::max(worstJ, (J - ref->jacobian).norm() / scale);
        worstBasis = std::max(worstBasis, (at2(out.at(p + "tangent"), i) - ref->tangent).norm() / scale);
        worstBasis = std::max(worstBasis, (at2(out.at(p + "normal"), i) - ref->normal).norm() / scale);
        worstBasis = std::max(worstBasis, (at2(out.at(p + "binormal"), i) - ref->binormal).norm() / scale);
      }
    }
    EXPECT_EQ(invalid, 2 * 24) << toString(kind);
    // float32: pixels ~600 carry a 6e-5 ulp; see docs/stereo.md "Device stages".
    EXPECT_LE(worstPx, 1e-3) << toString(kind);
    EXPECT_LE(worstJ, 2e-6) << toString(kind);
    EXPECT_LE(worstBasis, 2e-6) << toString(kind);
    std::printf("[ info ] %s project vs double: %.2e px, J %.2e rel, basis %.2e rel\n", toString(kind),
                worstPx, worstJ, worstBasis);
    if (kind == BackendKind::Cpu) {
      cpuOut = out;
      continue;
    }
    for (const auto& port : kProjectPorts) {
      const float scale = std::max(1.0f, maxAbs(cpuOut.at(port)));
      EXPECT_LE(maxAbsDiff(out.at(port), cpuOut.at(port)), eval::tolerance::kProject * scale)
          << toString(kind) << " " << port;
    }
  }
}

TEST(ProjectionBackends, DeprojectMatchesHostReference) {
  const StereoRig rig = makeTestRig(false);
  const std::vector<CurveFrame> frames = testFrames(29);
  auto inputs = frameImages(frames, kW, kH);
  // Displacements: a clean 3-D move plus 0.3 px of noise, so the residual is non-zero.
  std::mt19937 rng(4);
  std::normal_distribution<double> noise(0.0, 0.3);
  std::uniform_real_distribution<double> c(-1.5, 1.5);
  Image dl(kW, kH, 2), dr(kW, kH, 2);
  for (int i = 0; i < kW * kH; ++i) {
    const Eigen::Vector3d dp(c(rng), c(rng), c(rng));
    auto ref = tryProjectFrame(leftView(rig), frames[i]);
    auto refR = tryProjectFrame(rightView(rig), frames[i]);
    for (int k = 0; k < 2; ++k) {
      dl.data()[2 * i + k] = static_cast<float>((ref ? (ref->jacobian * dp)(k) : 0.0) + noise(rng));
      dr.data()[2 * i + k] = static_cast<float>((refR ? (refR->jacobian * dp)(k) : 0.0) + noise(rng));
    }
  }
  inputs["left_displacement"] = dl;
  inputs["right_displacement"] = dr;
  const std::vector<std::string> ports = {"displacement", "coefficients", "deprojection_residual",
                                          "deprojection_valid"};
  std::map<std::string, Image> cpuOut;
  for (BackendKind kind : availableBackends()) {
    std::string why;
    auto backend = makeBackend(kind, &why);
    ASSERT_TRUE(backend) << why;
    const auto out = runStage(*backend, makeDeprojectStage(toProjectionParams(rig)), inputs, ports);
    double worstRel = 0, worstRes = 0, worstCond = 0;
    int invalid = 0;
    for (int i = 0; i < kW * kH; ++i) {
      const float valid = out.at("deprojection_valid").data()[i];
      const bool inFront =
          tryProjectFrame(leftView(rig), frames[i]) && tryProjectFrame(rightView(rig), frames[i]);
      ASSERT_EQ(valid, inFront ? 1.0f : 0.0f) << toString(kind) << " sample " << i;
      if (!inFront) {
        ++invalid;
        EXPECT_EQ(at3(out.at("displacement"), i), Eigen::Vector3d::Zero());
        continue;
      }
      const Deprojection ref = deproject(rig, frames[i], at2(dl, i), at2(dr, i));
      // Float error grows with the condition number of A (QR on device).
      const double tol = 4e-6 * ref.conditionNumber;
      const double rel = (at3(out.at("displacement"), i) - ref.displacement).norm() / ref.displacement.norm();
      worstRel = std::max(worstRel, rel);
      worstCond = std::max(worstCond, ref.conditionNumber);
      EXPECT_LE(rel, tol) << toString(kind) << " sample " << i;
      EXPECT_LE((at3(out.at("coefficients"), i) - ref.coefficients).norm() / ref.coefficients.norm(), tol);
      worstRes = std::max(worstRes, std::abs(out.at("deprojection_residual").data()[i] - ref.residual));
    }
    EXPECT_EQ(invalid, 14) << toString(kind);
    EXPECT_LE(worstRes, 1e-4) << toString(kind);
    std::printf("[ info ] %s deproject vs double: %.2e rel (max cond %.1f), residual %.2e px\n",
                toString(kind), worstRel, worstCond, worstRes);
    if (kind == BackendKind::Cpu) {
      cpuOut = out;
      continue;
    }
    for (const auto& port : ports) {
      const float scale = std::max(1.0f, maxAbs(cpuOut.at(port)));
      EXPECT_LE(maxAbsDiff(out.at(port), cpuOut.at(port)), eval::tolerance::kDeproject * scale)
          << toString(kind) << " " << port;
    }
  }
}

TEST(ProjectionBackends, RankDeficientDeprojectionIsFlagged) {
  // Right camera 100 mm ahead on the same axis: samples on that axis are on
  // the baseline (host: Error; device: valid 0); others stay valid.
  StereoRig rig = makeTestRig(false);
  rig.right = rig.left;
  rig.rightFromLeft.R.setIdentity();
  rig.rightFromLeft.t = Eigen::Vector3d(0, 0, -100);
  // Rotated frames, so the deficiency is not an exactly zero column.
  std::mt19937 rng(2);
  std::vector<CurveFrame> frames{randomFrame(rng), randomFrame(rng), randomFrame(rng), randomFrame(rng)};
  frames[0].point = Eigen::Vector3d(0, 0, 400);
  frames[1].point = Eigen::Vector3d(30, -20, 400);
  frames[2].point = Eigen::Vector3d(0, 0, 250);
  frames[3].point = Eigen::Vector3d(-40, 10, 300);
  for (int i : {0, 2}) EXPECT_THROW(deproject(rig, frames[i], {1, 1}, {1, 1}), Error) << i;
  for (int i : {1, 3}) EXPECT_NO_THROW(deproject(rig, frames[i], {1, 1}, {1, 1})) << i;
  auto inputs = frameImages(frames, 4, 1);
  inputs["left_displacement"] = Image(4, 1, 2, 1.0f);
  inputs["right_displacement"] = Image(4, 1, 2, 1.0f);
  for (BackendKind kind : availableBackends()) {
    std::string why;
    auto backend = makeBackend(kind, &why);
    ASSERT_TRUE(backend) << why;
    const auto out =
        runStage(*backend, makeDeprojectStage(toProjectionParams(rig)), inputs, {"deprojection_valid"});
    const float* v = out.at("deprojection_valid").data();
    EXPECT_EQ(v[0], 0.0f) << toString(kind);
    EXPECT_EQ(v[1], 1.0f) << toString(kind);
    EXPECT_EQ(v[2], 0.0f) << toString(kind);
    EXPECT_EQ(v[3], 1.0f) << toString(kind);
  }
}

TEST(ProjectionBackends, BadInputIsRejected) {
  const StereoRig rig = makeTestRig(false);
  ProjectionParams p = toProjectionParams(rig);
  ProjectionParams bad = p;
  bad.left.fx = 0;
  EXPECT_THROW(makeProjectStage(bad), Error);
  bad = p;
  bad.right.rotation[0] = 1.5;  // not orthogonal
  EXPECT_THROW(makeDeprojectStage(bad), Error);
  bad = p;
  bad.minDepth = std::nan("");
  EXPECT_THROW(makeProjectStage(bad), Error);
  bad = p;
  bad.rcond = 0;
  EXPECT_THROW(makeDeprojectStage(bad), Error);

  std::mt19937 rng(1);
  std::vector<CurveFrame> frames{randomFrame(rng), randomFrame(rng), randomFrame(rng)};
  auto backend = makeBackend(BackendKind::Cpu, nullptr);
  // Mismatched sample counts.
  auto inputs = frameImages(frames, 3, 1);
  inputs["normals"] = Image(2, 1, 3);
  EXPECT_THROW(runStage(*backend, makeProjectStage(p), inputs, {"left_pixel"}), Error);
  // Non-finite samples.
  inputs = frameImages(frames, 3, 1);
  inputs["points"].data()[4] = std::nanf("");
  try {
    runStage(*backend, makeProjectStage(p), inputs, {"left_pixel"});
    FAIL() << "no error for a NaN sample";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::InvalidImage);
  }
  // Wrong channel count.
  inputs = frameImages(frames, 3, 1);
  inputs["tangents"] = Image(3, 1, 2);
  EXPECT_THROW(runStage(*backend, makeProjectStage(p), inputs, {"left_pixel"}), Error);
}
