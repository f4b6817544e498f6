#include "strand/eval/bench_inputs.hpp"

#include <Eigen/Geometry>
#include <Eigen/QR>
#include <map>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <random>

#include "strand/error.hpp"
#include "strand/eval/flow_eval_synthetic.hpp"
#include "strand/eval/synthetic_scene.hpp"
#include "strand/geometry/rectify_maps.hpp"
#include "strand/geometry/stereo_rectify.hpp"
#include "strand/io/convert.hpp"
#include "strand/pipeline.hpp"
#include "strand/projection.hpp"
#include "strand/remap.hpp"
#include "strand/reproject.hpp"

namespace strand::eval {

geometry::StereoRig benchRig(int width, int height) {
  geometry::StereoRig rig;
  const double f = 1.25 * width;
  rig.left.K << f, 0, 0.5 * (width - 1) + 1.5, 0, f, 0.5 * (height - 1) - 2.0, 0, 0, 1;
  rig.left.distortion = {-0.21, 0.08, 0.0012, -0.0007, -0.01};
  rig.right.K << 1.01 * f, 0, 0.5 * (width - 1) - 3.0, 0, 1.01 * f, 0.5 * (height - 1) + 1.0, 0, 0, 1;
  rig.right.distortion = {-0.18, 0.05, -0.0009, 0.0011, 0.004};
  rig.left.width = rig.right.width = width;
  rig.left.height = rig.right.height = height;
  rig.rightFromLeft.R =
      (Eigen::AngleAxisd(-0.06, Eigen::Vector3d::UnitY()) * Eigen::AngleAxisd(0.01, Eigen::Vector3d::UnitX()))
          .toRotationMatrix();
  rig.rightFromLeft.t = Eigen::Vector3d(-60.0, 0.4, 1.2);
  geometry::rectifyRig(rig);
  return rig;
}

Image benchRemapMap(int width, int height) {
  return geometry::rectificationMaps(benchRig(width, height)).left;
}

std::vector<geometry::CurveFrame> benchFrames(int count, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0), z(250.0, 450.0);
  std::vector<geometry::CurveFrame> frames(static_cast<std::size_t>(count));
  for (auto& f : frames) {
    const double depth = z(rng);
    f.point = Eigen::Vector3d(u(rng) * 0.25 * depth, u(rng) * 0.2 * depth, depth);
    Eigen::Matrix3d M;
    for (int i = 0; i < 9; ++i) M(i / 3, i % 3) = u(rng);
    const Eigen::Matrix3d Qm = Eigen::HouseholderQR<Eigen::Matrix3d>(M).householderQ();
    f.tangent = Qm.col(0);
    f.normal = Qm.col(1);
    f.binormal = Qm.col(0).cross(Qm.col(1));
  }
  return frames;
}

Image benchDisparity(int width, int height) {
  Image d(width, height, 1);
  std::mt19937 rng(12);
  std::uniform_real_distribution<float> u(4.0f, 80.0f);
  for (std::size_t i = 0; i < d.pixelCount(); ++i) d.data()[i] = u(rng);
  return d;
}

Image SyntheticBenchInputs::scene(int width, int height) {
  return io::toGrey(makeSutureScene(width, height, kBenchSceneSeed));
}

std::map<std::string, Image> SyntheticBenchInputs::movingPair(int width, int height) {
  // A known sub-pixel motion, so the work is that of a real pair (the flow
  // solver's cost does not depend on the content, but a zero flow would let a
  // broken stage look fast).
  const auto motion = [](double x, double y, double* ox, double* oy) {
    *ox = x + 1.3;
    *oy = y - 0.7;
  };
  const SyntheticFlowPair pair = makeWarpedPair(width, height, motion, kBenchSceneSeed, 8);
  return {{"previous", pair.frame1}, {"image", pair.frame2}};
}

std::map<std::string, Image> curveFrameImages(const std::vector<geometry::CurveFrame>& frames, int width,
                                              int height) {
  Image pts(width, height, 3), tan(width, height, 3), nor(width, height, 3), bin(width, height, 3);
  for (std::size_t i = 0; i < frames.size(); ++i) {
    for (int k = 0; k < 3; ++k) {
      pts.data()[3 * i + k] = static_cast<float>(frames[i].point(k));
      tan.data()[3 * i + k] = static_cast<float>(frames[i].tangent(k));
      nor.data()[3 * i + k] = static_cast<float>(frames[i].normal(k));
      bin.data()[3 * i + k] = static_cast<float>(frames[i].binormal(k));
    }
  }
  return {{"points", pts}, {"tangents", tan}, {"normals", nor}, {"binormals", bin}};
}

std::map<std::string, Image> SyntheticBenchInputs::curveSamples(int w, int h) {
  return curveFrameImages(benchFrames(w * h), w, h);
}

ProjectionParams SyntheticBenchInputs::projection() {
  return geometry::toProjectionParams(benchRig(640, 480));
}

ReprojectParams SyntheticBenchInputs::reprojection() {
  return geometry::toReprojectParams(benchRig(640, 480));
}

}  // namespace strand::eval
