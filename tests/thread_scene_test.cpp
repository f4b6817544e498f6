// The stereo thread scene generator (eval/synthetic_thread.hpp) and
// `strand synth-thread`: truth that lands on the rendered thread in both
// views, the motions of Jackson 2016's experiments (11.3 mm/s figure-8,
// 9.7 mm/s pull), the pattern of Eq. 3.20, the rig file and the epipolar
// geometry of the truth.
#include <gtest/gtest.h>

#include <unistd.h>
#include <Eigen/Geometry>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "strand/error.hpp"
#include "strand/eval/synthetic_thread.hpp"
#include "strand/geometry/camera_model.hpp"
#include "strand/geometry/rig_io.hpp"
#include "strand/io/json.hpp"
#include "support/cli_fixture.hpp"

namespace strand::eval {
namespace {

constexpr double kPi = std::numbers::pi;

ThreadSceneOptions smallOptions() {
  ThreadSceneOptions o;
  o.width = 160;
  o.height = 120;
  o.diameterMm = 1.5;  // about 1.3 px at this size
  return o;
}

double sample(const cv::Mat& image, const Eigen::Vector2d& p) {
  cv::Mat patch;
  cv::getRectSubPix(image, cv::Size(1, 1), cv::Point2f(static_cast<float>(p.x()), static_cast<float>(p.y())),
                    patch, CV_32F);
  return patch.at<float>(0, 0);
}

// The fraction of visible truth points at which the view is darker by at
// least `margin` grey levels (the tissue rarely is, by 25) than 4 px to either side across the thread.
double darkRidgeFraction(const cv::Mat& image, const geometry::View& view, const tracking::ThreadCurve& curve,
                         double margin) {
  int visible = 0, dark = 0;
  for (double u : curve.parametersEvery(1.0)) {
    const geometry::CurveFrame f = curve.frame(u);
    const geometry::FrameProjection p = geometry::projectFrame(view, f);
    if (p.pixel.x() < 6 || p.pixel.y() < 6 || p.pixel.x() > image.cols - 7 || p.pixel.y() > image.rows - 7)
      continue;
    if (p.tangent.norm() < 1e-9) continue;
    const Eigen::Vector2d across = Eigen::Vector2d(-p.tangent.y(), p.tangent.x()).normalized();
    const double on = sample(image, p.pixel);
    const double off = 0.5 * (sample(image, p.pixel + 4 * across) + sample(image, p.pixel - 4 * across));
    ++visible;
    dark += on < off - margin ? 1 : 0;
  }
  EXPECT_GT(visible, 20) << "the thread should be in view";
  return visible ? static_cast<double>(dark) / visible : 0.0;
}

TEST(ThreadScene, TruthLandsOnTheDarkThreadInBothViews) {
  for (ThreadCase c :
       {ThreadCase::Pattern, ThreadCase::PatternPlus15Y, ThreadCase::Figure8, ThreadCase::Pulled}) {
    const ThreadScene scene(c, smallOptions());
    const std::vector<tracking::ThreadCurve> threads = scene.threads(5);
    ASSERT_EQ(threads.size(), 1u);
    const StereoPicture pair = scene.render(5, threads);
    ASSERT_EQ(pair.left.size(), cv::Size(160, 120));
    ASSERT_EQ(pair.left.type(), CV_8UC1);
    const double left = darkRidgeFraction(pair.left, geometry::leftView(scene.rig()), threads[0], 25);
    const double right = darkRidgeFraction(pair.right, geometry::rightView(scene.rig()), threads[0], 25);
    EXPECT_GT(left, 0.9) << toString(c);
    EXPECT_GT(right, 0.9) << toString(c);
    // Without the thread, the same test finds no ridge there.
    const StereoPicture empty = scene.render(5, {});
    EXPECT_LT(darkRidgeFraction(empty.left, geometry::leftView(scene.rig()), threads[0], 25), 0.1)
        << toString(c);
  }
}

TEST(ThreadScene, EveryCaseKeepsItsThreadsInView) {
  for (const std::string& name : threadCaseNames()) {
    const ThreadScene scene(parseThreadCase(name), smallOptions());
    // Through the figure-8's period, the pull out and back, the knot's tightening.
    for (int frame : {0, 3, 108, 216, 300, 432, 600}) {
      const std::vector<tracking::ThreadCurve> threads = scene.threads(frame);
      ASSERT_FALSE(threads.empty()) << name;
      for (const tracking::ThreadCurve& t : threads) {
        for (const geometry::View& v : {geometry::leftView(scene.rig()), geometry::rightView(scene.rig())}) {
          const Eigen::Matrix3Xd p = t.pointsEvery(1.0);
          for (Eigen::Index i = 0; i < p.cols(); ++i) {
            const Eigen::Vector2d uv = geometry::projectPixel(v, p.col(i));
            EXPECT_TRUE(uv.x() >= 0 && uv.y() >= 0 && uv.x() <= 159 && uv.y() <= 119)
                << name << " frame " << frame << ": point " << i << " projects to " << uv.transpose();
            EXPECT_LT(p(2, i), kTissueDepthMm) << name << ": the thread lies in front of the tissue";
          }
        }
      }
    }
  }
}

TEST(ThreadScene, PulledThreadLengthChangesAt9_7MillimetresPerSecond) {
  const ThreadScene scene(ThreadCase::Pulled, smallOptions());
  std::vector<double> length;
  for (int f = 0; f <= 30; ++f) length.push_back(scene.threads(f).at(0).length());
  for (int f = 1; f <= 30; ++f) EXPECT_NEAR((length[f] - length[f - 1]) * 30.0, kPullSpeedMmPerS, 0.05) << f;
  EXPECT_NEAR(length[30] - length[0], kPullSpeedMmPerS, 0.01);
  // The truth file's length is the same.
  EXPECT_NEAR(scene.truth(30)["threads"][0]["length_mm"].get<double>(), length[30], 1e-5);
  // The end at the fixed point stays put.
  EXPECT_LT((scene.threads(0)[0].point(0) - scene.threads(30)[0].point(0)).norm(), 1e-6);
}

TEST(ThreadScene, Figure8MovingEndAverages11_3MillimetresPerSecond) {
  ThreadSceneOptions o = smallOptions();
  o.fps = 30;
  const ThreadScene scene(ThreadCase::Figure8, o);
  double travelled = 0;
  Eigen::Vector3d prev = scene.threads(0)[0].point(1);
  const Eigen::Vector3d fixedEnd = scene.threads(0)[0].point(0);
  for (int f = 1; f <= 60; ++f) {
    const tracking::ThreadCurve t = scene.threads(f)[0];
    travelled += (t.point(1) - prev).norm();
    prev = t.point(1);
    EXPECT_LT((t.point(0) - fixedEnd).norm(), 1e-6) << "one end is fixed";
    EXPECT_NEAR(t.length(), kFigure8ThreadMm, 0.2) << "the thread keeps its length";
  }
  EXPECT_NEAR(travelled / 2.0, kFigure8SpeedMmPerS, 0.02 * kFigure8SpeedMmPerS);
  // The end moves in two dimensions (a figure-8, not a line).
  const Eigen::Vector3d a = figure8MovingEnd(0), b = figure8MovingEnd(0.8), c = figure8MovingEnd(1.6);
  EXPECT_GT((b - a).cross(c - a).norm(), 10.0);
}

TEST(ThreadScene, PatternIsEquation3_20InMillimetres) {
  const double length = threadCaseShapes(ThreadCase::Pattern, 0).at(0).length();
  EXPECT_NEAR(length, 250.9, 0.3);  // the thesis's length of the pattern
  const double turn = 15 * kPi / 180;
  for (auto [c, expected] :
       {std::pair{ThreadCase::Pattern, Eigen::Vector3d(0, 0, 1)},
        std::pair{ThreadCase::PatternPlus15X, Eigen::Vector3d(0, -std::sin(turn), std::cos(turn))},
        std::pair{ThreadCase::PatternMinus15Y, Eigen::Vector3d(-std::sin(turn), 0, std::cos(turn))}}) {
    const Eigen::Matrix3Xd p = threadCaseShapes(c, 0).at(0).pointsEvery(1.0);
    // The plane of the points: its normal is the camera axis turned 15 degrees (or 0).
    const Eigen::Vector3d mean = p.rowwise().mean();
    const Eigen::JacobiSVD<Eigen::Matrix3Xd> svd(p.colwise() - mean, Eigen::ComputeFullU);
    const Eigen::Vector3d normal = svd.matrixU().col(2);
    const double tilt = std::acos(std::min(1.0, std::fabs(normal.z()))) * 180 / kPi;
    EXPECT_NEAR(tilt, c == ThreadCase::Pattern ? 0.0 : 15.0, 0.01) << toString(c);
    EXPECT_GT(std::fabs(normal.dot(expected)), 1 - 1e-9) << toString(c) << ": normal " << normal.transpose();
    EXPECT_NEAR(threadCaseShapes(c, 0).at(0).length(), length, 1e-3) << "tilting keeps the length";
  }
  // Every 1 mm point lies on a(theta): the distance to a dense sampling.
  const Eigen::Matrix3Xd p = threadCaseShapes(ThreadCase::Pattern, 0).at(0).pointsEvery(1.0);
  double worst = 0;
  for (Eigen::Index i = 0; i < p.cols(); ++i) {
    double best = 1e9;
    for (int k = 0; k <= 20000; ++k) {
      const Eigen::Vector2d a = calibrationPatternPoint(-kPi / 4 + 1.25 * kPi * k / 20000);
      const Eigen::Vector2d q = kSceneCentre.head<2>() + a - calibrationPatternCentre();
      best = std::min(best, std::hypot(p(0, i) - q.x(), p(1, i) - q.y()));
    }
    worst = std::max(worst, best);
  }
  EXPECT_LT(worst, 0.05);
}

TEST(ThreadScene, CrossingThreadsPassThreeMillimetresApart) {
  const std::vector<tracking::ThreadCurve> threads = threadCaseShapes(ThreadCase::Crossing, 1.0);
  ASSERT_EQ(threads.size(), 2u);
  const Eigen::Matrix3Xd a = threads[0].points(threads[0].evenlySpacedParameters(2000));
  const Eigen::Matrix3Xd b = threads[1].points(threads[1].evenlySpacedParameters(2000));
  double closest = 1e9, closestXY = 1e9;
  for (Eigen::Index i = 0; i < a.cols(); ++i) {
    for (Eigen::Index j = 0; j < b.cols(); ++j) {
      closest = std::min(closest, (a.col(i) - b.col(j)).norm());
      closestXY = std::min(closestXY, (a.col(i) - b.col(j)).head<2>().norm());
    }
  }
  EXPECT_NEAR(closest, 3.0, 0.2);
  EXPECT_LT(closestXY, 0.2) << "they cross as seen along the camera axis";
}

TEST(ThreadScene, KnotHasAThreadCrossingItselfAndTightens) {
  const auto selfApproach = [](const tracking::ThreadCurve& t) {
    const std::vector<double> u = t.parametersEvery(0.25);
    const Eigen::Matrix3Xd p = t.points(u);
    double closest = 1e9;
    for (Eigen::Index i = 0; i < p.cols(); ++i)
      for (Eigen::Index j = i + 40; j < p.cols(); ++j)
        closest = std::min(closest, (p.col(i) - p.col(j)).norm());
    return closest;  // between points more than 10 mm apart along the thread
  };
  const tracking::ThreadCurve loose = threadCaseShapes(ThreadCase::Knot, 0).at(0);
  const tracking::ThreadCurve tight = threadCaseShapes(ThreadCase::Knot, 4).at(0);
  EXPECT_LT(selfApproach(loose), 3.0);
  EXPECT_LT(tight.length(), loose.length() - 10.0);
}

TEST(ThreadScene, TruthPointsSatisfyTheEpipolarConstraint) {
  const ThreadScene scene(ThreadCase::Figure8, smallOptions());
  const geometry::StereoRig& rig = scene.rig();
  const Eigen::Matrix3Xd p = scene.threads(7)[0].pointsEvery(1.0);
  std::vector<cv::Point2d> left, right;
  for (Eigen::Index i = 0; i < p.cols(); ++i) {
    const Eigen::Vector2d l = geometry::projectPixel(geometry::leftView(rig), p.col(i));
    const Eigen::Vector2d r = geometry::projectPixel(geometry::rightView(rig), p.col(i));
    left.emplace_back(l.x(), l.y());
    right.emplace_back(r.x(), r.y());
    // x_r^T F x_l = 0 in undistorted pixels.
    const Eigen::Vector2d lu = geometry::undistortPixel(rig.left, l),
                          ru = geometry::undistortPixel(rig.right, r);
    EXPECT_NEAR(ru.homogeneous().dot(rig.F * lu.homogeneous()), 0.0, 1e-9);
  }
  cv::Mat K1, D1, K2, D2, R1, R2, P1, P2;
  cv::eigen2cv(rig.left.K, K1);
  cv::eigen2cv(rig.right.K, K2);
  D1 = cv::Mat(rig.left.distortion).clone().reshape(1, 1);
  D2 = cv::Mat(rig.right.distortion).clone().reshape(1, 1);
  cv::eigen2cv(rig.R1, R1);
  cv::eigen2cv(rig.R2, R2);
  cv::eigen2cv(rig.P1, P1);
  cv::eigen2cv(rig.P2, P2);
  std::vector<cv::Point2d> leftRect, rightRect;
  cv::undistortPoints(left, leftRect, K1, D1, R1, P1);
  cv::undistortPoints(right, rightRect, K2, D2, R2, P2);
  for (std::size_t i = 0; i < left.size(); ++i) {
    EXPECT_NEAR(leftRect[i].y, rightRect[i].y, 1e-3) << "point " << i;
    EXPECT_GT(leftRect[i].x - rightRect[i].x, 1.0) << "positive disparity";
  }
  // The rig really is verged and distorted: raw rows differ.
  double rawDy = 0;
  for (std::size_t i = 0; i < left.size(); ++i) rawDy = std::max(rawDy, std::fabs(left[i].y - right[i].y));
  EXPECT_GT(rawDy, 0.01);
}

TEST(ThreadScene, RigFileRoundTrips) {
  const std::filesystem::path dir = "thread_scene_rig_" + std::to_string(::getpid());
  std::filesystem::create_directories(dir);
  const geometry::StereoRig rig = makeThreadRig(128, 96);
  geometry::writeRig((dir / "rig.yml").string(), rig);
  const geometry::StereoRig back = geometry::readRig((dir / "rig.yml").string());
  std::filesystem::remove_all(dir);
  EXPECT_EQ(back.left.width, 128);
  EXPECT_EQ(back.left.height, 96);
  EXPECT_LT((back.left.K - rig.left.K).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_LT((back.right.K - rig.right.K).cwiseAbs().maxCoeff(), 1e-9);
  for (int i = 0; i < 5; ++i) EXPECT_NEAR(back.right.distortion[i], rig.right.distortion[i], 1e-12);
  EXPECT_LT((back.rightFromLeft.R - rig.rightFromLeft.R).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT((back.rightFromLeft.t - rig.rightFromLeft.t).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT((back.P2 - rig.P2).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_LT((back.Q - rig.Q).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_NEAR(rig.rightFromLeft.t.norm(), kRigBaselineMm, 1e-9);
}

TEST(ThreadScene, SeedDecidesTextureAndNoise) {
  const ThreadScene a(ThreadCase::Crossing, smallOptions());
  const ThreadScene b(ThreadCase::Crossing, smallOptions());
  ThreadSceneOptions other = smallOptions();
  other.seed = 2;
  const ThreadScene c(ThreadCase::Crossing, other);
  EXPECT_EQ(cv::norm(a.render(2).left, b.render(2).left, cv::NORM_INF), 0.0);
  EXPECT_GT(cv::norm(a.render(2).left, c.render(2).left, cv::NORM_INF), 10.0);
  EXPECT_EQ(a.truth(2).dump(), c.truth(2).dump()) << "the shape does not depend on the seed";
}

TEST(ThreadScene, TruthRecordsFrameLengthPointsAndControlPoints) {
  const ThreadScene scene(ThreadCase::Knot, smallOptions());
  const io::Json j = scene.truth(4);
  EXPECT_EQ(j["frame"], 4);
  EXPECT_NEAR(j["time_s"].get<double>(), 4.0 / 30, 1e-6);
  EXPECT_EQ(j["case"], "knot");
  ASSERT_EQ(j["threads"].size(), 1u);
  const io::Json& t = j["threads"][0];
  const tracking::ThreadCurve curve = scene.threads(4)[0];
  EXPECT_EQ(t["points_mm"].size(), curve.parametersEvery(1.0).size());
  EXPECT_EQ(t["control_points_mm"].size(), static_cast<std::size_t>(curve.controlCount()));
  EXPECT_EQ(t["knots"].size(), static_cast<std::size_t>(curve.controlCount() + 4));
  // Rebuilding the curve from the file gives the same thread.
  Eigen::Matrix3Xd c(3, curve.controlCount());
  for (int i = 0; i < curve.controlCount(); ++i)
    for (int k = 0; k < 3; ++k) c(k, i) = t["control_points_mm"][i][k].get<double>();
  Eigen::VectorXd knots(curve.controlCount() + 4);
  for (Eigen::Index i = 0; i < knots.size(); ++i) knots(i) = t["knots"][i].get<double>();
  EXPECT_NEAR(tracking::ThreadCurve(c, knots).length(), t["length_mm"].get<double>(), 1e-4);
  const auto& p1 = t["points_mm"][1];
  const auto& p2 = t["points_mm"][2];
  const double chord =
      std::hypot(p1[0].get<double>() - p2[0].get<double>(), p1[1].get<double>() - p2[1].get<double>(),
                 p1[2].get<double>() - p2[2].get<double>());
  EXPECT_GT(chord, 0.5);
  EXPECT_LE(chord, 1.0 + 1e-6);
}

TEST(ThreadScene, BadCaseAndOptionsAreRejected) {
  const std::string message = test::errorOf([] { parseThreadCase("spaghetti"); }, ErrorCode::InvalidArgument);
  EXPECT_NE(message.find("spaghetti"), std::string::npos) << message;
  EXPECT_NE(message.find("figure8"), std::string::npos) << "lists the cases: " << message;
  ThreadSceneOptions o;
  o.width = 8;
  EXPECT_THROW(o.validate(), Error);
  o = {};
  o.width = 640;
  o.height = 200;  // the scene would not fit
  EXPECT_THROW(o.validate(), Error);
  o = {};
  o.fps = 0;
  EXPECT_THROW(o.validate(), Error);
  o = {};
  o.diameterMm = -1;
  EXPECT_THROW(ThreadScene(ThreadCase::Knot, o), Error);
}

class SynthThreadCli : public test::CliFixture {
 protected:
  SynthThreadCli() : CliFixture("strand_synth_thread_") {}
};

TEST_F(SynthThreadCli, WritesPairsRigAndTruth) {
  const test::CliRun r =
      run("synth-thread pulled --out " + path("o") + " --frames 3 --size 128x96 --fps 10 --seed 4");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("pulled: 3 frames of 128x96 at 10 fps"), std::string::npos) << r.out;
  EXPECT_EQ(test::filesIn(path("o/left")), 3u);
  EXPECT_EQ(test::filesIn(path("o/right")), 3u);
  EXPECT_TRUE(std::filesystem::exists(path("o/left/frame_000002_left.png")));
  const cv::Mat img = cv::imread(path("o/right/frame_000000_right.png"), cv::IMREAD_UNCHANGED);
  EXPECT_EQ(img.size(), cv::Size(128, 96));
  const geometry::StereoRig rig = geometry::readRig(path("o/rig.yml"));
  EXPECT_EQ(rig.left.width, 128);
  std::ifstream truth(path("o/truth.jsonl"));
  std::string line;
  std::vector<io::Json> lines;
  while (std::getline(truth, line)) lines.push_back(io::Json::parse(line));
  ASSERT_EQ(lines.size(), 3u);
  EXPECT_EQ(lines[2]["frame"], 2);
  // 10 fps: 0.1 s per frame, 0.97 mm of thread more per frame.
  EXPECT_NEAR(
      lines[2]["threads"][0]["length_mm"].get<double>() - lines[0]["threads"][0]["length_mm"].get<double>(),
      2 * 0.97, 0.01);
}

TEST_F(SynthThreadCli, JsonNamesWhatWasWritten) {
  const test::CliRun r =
      run("synth-thread crossing --json --quiet --out " + path("j") + " --frames 2 --size 128x96");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(r.err.empty()) << "--quiet: no progress: " << r.err;
  const io::Json j = io::Json::parse(r.out, nullptr, false);
  ASSERT_FALSE(j.is_discarded()) << r.out;
  EXPECT_EQ(j.at("case"), "crossing");
  EXPECT_EQ(j.at("frames"), 2);
  EXPECT_EQ(j.at("threads"), 2);
  EXPECT_EQ(test::filesIn(j.at("files").at("left").get<std::string>()), 2u);
  EXPECT_EQ(geometry::readRig(j.at("files").at("rig").get<std::string>()).left.width, 128);
  EXPECT_GT(j.at("length_mm").at("min").get<double>(), 10.0);
}

TEST_F(SynthThreadCli, WritesVideosWithVideo) {
  const test::CliRun r =
      run("synth-thread crossing --out " + path("v") + " --frames 2 --size 128x96 --video");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_GT(std::filesystem::file_size(path("v/left.avi")), 0u);
  EXPECT_GT(std::filesystem::file_size(path("v/right.avi")), 0u);
  EXPECT_FALSE(std::filesystem::exists(path("v/left")));
}

TEST_F(SynthThreadCli, BadInputExitsTwo) {
  const std::string out = " --out " + path("o");
  expectBadInput("synth-thread spaghetti" + out, "figure8");
  expectBadInput("synth-thread" + out, "CASE");
  expectBadInput("synth-thread knot", "--out");
  expectBadInput("synth-thread knot --size 0x96" + out, "--size");
  expectBadInput("synth-thread knot --size 128" + out, "--size");
  expectBadInput("synth-thread knot --frames 0" + out, "--frames");
  expectBadInput("synth-thread knot --fps 0" + out, "--fps");
  EXPECT_FALSE(std::filesystem::exists(path("o/truth.jsonl")));
}

}  // namespace
}  // namespace strand::eval
