// Shared fixtures of the remap, projection and reproject tests: a synthetic
// calibrated rig (rectified with cv::stereoRectify), random curve frames,
// and a one-stage pipeline runner.
#pragma once

#include <Eigen/Geometry>
#include <Eigen/QR>
#include <map>
#include <memory>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <random>
#include <string>
#include <vector>

#include "strand/eval/backend_validation.hpp"
#include "strand/eval/bench_inputs.hpp"
#include "strand/geometry/camera.hpp"
#include "strand/geometry/projection.hpp"
#include "strand/geometry/stereo_rectify.hpp"
#include "strand/pipeline.hpp"

namespace strand::test {

// A 640x480 rig: 60 mm baseline, a few degrees of vergence, OpenCV
// distortion on both cameras, rectified by cv::stereoRectify.
inline geometry::StereoRig makeTestRig(bool rectify = true) {
  geometry::StereoRig rig;
  rig.left.K << 800, 0, 321.5, 0, 790, 242.25, 0, 0, 1;
  rig.left.distortion = {-0.21, 0.08, 0.0012, -0.0007, -0.01};
  rig.left.width = 640;
  rig.left.height = 480;
  rig.right.K << 812, 0, 316.0, 0, 805, 236.5, 0, 0, 1;
  rig.right.distortion = {-0.18, 0.05, -0.0009, 0.0011, 0.004};
  rig.right.width = 640;
  rig.right.height = 480;
  rig.rightFromLeft.R =
      (Eigen::AngleAxisd(-0.06, Eigen::Vector3d::UnitY()) *
       Eigen::AngleAxisd(0.01, Eigen::Vector3d::UnitX()) * Eigen::AngleAxisd(0.005, Eigen::Vector3d::UnitZ()))
          .toRotationMatrix();
  rig.rightFromLeft.t = Eigen::Vector3d(-60.0, 0.4, 1.2);
  if (!rectify) return rig;
  geometry::rectifyRig(rig);
  return rig;
}

// A random orthonormal right-handed frame at a point inside both views
// (depth 250..450 mm, within about 15 degrees of the left optical axis).
inline geometry::CurveFrame randomFrame(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0), z(250.0, 450.0);
  geometry::CurveFrame f;
  const double depth = z(rng);
  f.point = Eigen::Vector3d(u(rng) * 0.25 * depth, u(rng) * 0.2 * depth, depth);
  Eigen::Matrix3d M;
  for (int i = 0; i < 9; ++i) M(i / 3, i % 3) = u(rng);
  Eigen::Matrix3d Qm = Eigen::HouseholderQR<Eigen::Matrix3d>(M).householderQ();
  if (Qm.determinant() < 0) Qm.col(2) = -Qm.col(2);
  f.tangent = Qm.col(0);
  f.normal = Qm.col(1);
  f.binormal = Qm.col(2);
  return f;
}

// Runs one stage over `inputs` (all the same size) and returns the named
// outputs.
inline std::map<std::string, Image> runStage(Backend& backend, std::unique_ptr<Stage> stage,
                                             const std::map<std::string, Image>& inputs,
                                             const std::vector<std::string>& readback) {
  return eval::runStageOnce(backend, std::move(stage), inputs, readback);
}

// Curve frames as the four 3-channel sample images of the projection stages.
inline std::map<std::string, Image> frameImages(const std::vector<geometry::CurveFrame>& frames, int width,
                                                int height) {
  return eval::curveFrameImages(frames, width, height);
}

}  // namespace strand::test
