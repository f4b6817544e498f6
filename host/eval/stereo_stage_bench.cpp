#include "strand/eval/stereo_stage_bench.hpp"

#include <Eigen/Geometry>
#include <Eigen/QR>
#include <map>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <random>

#include "strand/error.hpp"
#include "strand/eval/synthetic_scene.hpp"
#include "strand/geometry/rectify_maps.hpp"
#include "strand/io/convert.hpp"
#include "strand/pipeline.hpp"
#include "strand/projection.hpp"
#include "strand/remap.hpp"
#include "strand/reproject.hpp"

namespace strand::eval {

bool isStereoBenchStage(const std::string& stage) {
  return stage == "remap" || stage == "project" || stage == "deproject" || stage == "reproject";
}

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
  cv::Mat K1, D1(1, 5, CV_64F), K2, D2(1, 5, CV_64F), R, T, R1, R2, P1, P2, Q;
  cv::eigen2cv(rig.left.K, K1);
  cv::eigen2cv(rig.right.K, K2);
  for (int i = 0; i < 5; ++i) {
    D1.at<double>(0, i) = rig.left.distortion[i];
    D2.at<double>(0, i) = rig.right.distortion[i];
  }
  cv::eigen2cv(rig.rightFromLeft.R, R);
  cv::eigen2cv(rig.rightFromLeft.t, T);
  cv::stereoRectify(K1, D1, K2, D2, cv::Size(width, height), R, T, R1, R2, P1, P2, Q,
                    cv::CALIB_ZERO_DISPARITY, 0);
  cv::cv2eigen(R1, rig.R1);
  cv::cv2eigen(R2, rig.R2);
  cv::cv2eigen(P1, rig.P1);
  cv::cv2eigen(P2, rig.P2);
  cv::cv2eigen(Q, rig.Q);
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

namespace {

std::map<std::string, Image> sampleImages(int w, int h) {
  const auto frames = benchFrames(w * h);
  Image pts(w, h, 3), tan(w, h, 3), nor(w, h, 3), bin(w, h, 3);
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

}  // namespace

StageBenchResult benchStereoStage(Backend& backend, const StageBenchConfig& cfg) {
  require(isStereoBenchStage(cfg.stage), ErrorCode::InvalidArgument, "bench",
          "unknown stereo stage '" + cfg.stage + "' (expected remap, project, deproject or reproject)");
  require(cfg.frames >= 1, ErrorCode::InvalidArgument, "bench", "--frames must be at least 1");
  require(cfg.width > 0 && cfg.height > 0, ErrorCode::InvalidArgument, "bench", "size must be positive");
  const int w = cfg.width, h = cfg.height;
  std::map<std::string, Image> inputs;
  std::unique_ptr<Stage> stage;
  std::string readback;
  if (cfg.stage == "remap") {
    inputs = {{"image", io::toGrey(makeSutureScene(w, h, 11))}, {"map", benchRemapMap(w, h)}};
    stage = makeRemapStage(RemapParams{});
    readback = "remapped";
  } else if (cfg.stage == "reproject") {
    inputs = {{"disparity", benchDisparity(w, h)}};
    stage = makeReprojectStage(geometry::toReprojectParams(benchRig(640, 480)));
    readback = "xyz";
  } else {
    // Curve samples in front of a 640x480 rig, one per "pixel" of the frame.
    const ProjectionParams params = geometry::toProjectionParams(benchRig(640, 480));
    inputs = sampleImages(w, h);
    if (cfg.stage == "project") {
      stage = makeProjectStage(params);
      readback = "left_pixel";
    } else {
      inputs["left_displacement"] = Image(w, h, 2, 0.5f);
      inputs["right_displacement"] = Image(w, h, 2, -0.25f);
      stage = makeDeprojectStage(params);
      readback = "displacement";
    }
  }
  PipelineOptions opt;
  opt.inputs.clear();
  for (const auto& [name, img] : inputs) opt.inputs.push_back({name, img.channels()});
  // One frame at a time, as benchStage: overlapping frames on the cpu
  // drivers would count each other's work.
  opt.framesInFlight = 1;
  opt.warmupFrames = cfg.warmup;
  opt.readback = {readback};
  Pipeline p(backend, w, h, opt);
  const std::string label = stage->name();
  p.add(std::move(stage));
  std::vector<double> samples;
  for (int i = 0; i < cfg.warmup + cfg.frames; ++i) {
    const FrameResult r = p.wait(p.submit(inputs));
    if (r.frame < static_cast<std::uint64_t>(cfg.warmup)) continue;
    if (cfg.wall) {
      samples.push_back(r.latencyMs);
      continue;
    }
    double ms = 0;
    for (const auto& t : r.stageTimes) {
      if (t.label == label) ms += t.ms;
    }
    samples.push_back(ms);
  }
  return summarizeBench(backend, cfg.stage, cfg.wall, w, h, std::move(samples));
}

}  // namespace strand::eval
