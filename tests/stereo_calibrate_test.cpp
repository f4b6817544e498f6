// Stereo calibration from rendered chessboard pairs of a known rig: the
// library call and `strand calibrate-stereo` recover the intrinsics and
// extrinsics; rejected pairs are reported; too few or degenerate views fail.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>
#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <opencv2/core/eigen.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <sstream>
#include <tuple>

#include "strand/error.hpp"
#include "strand/eval/synthetic_target.hpp"
#include "strand/geometry/camera_model.hpp"
#include "strand/geometry/rig_io.hpp"
#include "strand/geometry/stereo_calibration.hpp"
#include "strand/io/json.hpp"
#include "support/test_support.hpp"

using namespace strand;
using namespace strand::geometry;
namespace fs = std::filesystem;

namespace {

constexpr double kDeg = M_PI / 180;

StereoRig truthRig() {
  StereoRig rig;
  rig.left.K << 610, 0, 322, 0, 608, 236, 0, 0, 1;
  rig.left.distortion = {-0.12, 0.06, 0.0008, -0.0005, 0};
  rig.right.K << 595, 0, 315, 0, 596, 244, 0, 0, 1;
  rig.right.distortion = {-0.10, 0.04, -0.0004, 0.0006, 0};
  rig.left.width = rig.right.width = 640;
  rig.left.height = rig.right.height = 480;
  // Right camera 100 mm to the right, turned 4 degrees inwards.
  rig.rightFromLeft =
      eval::lookAt(Eigen::Vector3d(100, 2, -3), Eigen::Vector3d(100 - 700 * std::tan(4 * kDeg), 2, 700),
                   Eigen::Vector3d(0.01, 1, 0));
  updateEpipolar(rig);
  return rig;
}

PatternSpec board() {
  PatternSpec p;
  p.kind = PatternKind::Chessboard;
  p.grid = {9, 6};
  p.spacing = 25;
  return p;
}

// Views of the board tilted in turn about x and y, with in-plane turns,
// spread over the field of view (the corners constrain the distortion).
std::vector<Pose> boardPoses() {
  const double v[][6] = {{50, 0, 520, 0, 0, 0},        {-20, -60, 470, 25, 0, 5},
                         {120, -60, 470, -25, 10, -5}, {-20, 60, 470, 10, 28, 8},
                         {120, 60, 470, -10, -28, -8}, {50, -70, 500, 22, 22, 0},
                         {50, 70, 500, -22, -18, 12},  {-30, 0, 480, 15, -25, -10},
                         {130, 0, 480, -15, 25, 10},   {50, 0, 430, 30, 0, 15}};
  std::vector<Pose> out;
  for (const auto& t : v) {
    Pose p;
    p.R = (Eigen::AngleAxisd(t[3] * kDeg, Eigen::Vector3d::UnitX()) *
           Eigen::AngleAxisd(t[4] * kDeg, Eigen::Vector3d::UnitY()) *
           Eigen::AngleAxisd(t[5] * kDeg, Eigen::Vector3d::UnitZ()))
              .toRotationMatrix();
    p.t = Eigen::Vector3d(t[0], t[1], t[2]) - p.R * Eigen::Vector3d(4 * 25, 2.5 * 25, 0);
    out.push_back(p);
  }
  return out;
}

cv::Mat noisy(cv::Mat img, unsigned seed) {
  cv::Mat n(img.size(), CV_16S);
  cv::theRNG().state = seed;
  cv::randn(n, 0, 2.0);
  cv::Mat out;
  img.convertTo(out, CV_16S);
  out += n;
  out.convertTo(out, CV_8U);
  return out;
}

// Rendered once for the whole suite.
struct Images {
  std::vector<cv::Mat> left, right;
  std::vector<std::string> names;
};

const Images& images() {
  static const Images imgs = [] {
    Images im;
    const StereoRig rig = truthRig();
    const auto poses = boardPoses();
    for (std::size_t i = 0; i < poses.size(); ++i) {
      im.left.push_back(
          noisy(eval::renderTarget({640, 480}, leftView(rig), board(), poses[i], 2), 10 + unsigned(i)));
      im.right.push_back(
          noisy(eval::renderTarget({640, 480}, rightView(rig), board(), poses[i], 2), 50 + unsigned(i)));
      im.names.push_back("view" + std::to_string(i));
    }
    return im;
  }();
  return imgs;
}

double rotationAngleDeg(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  return Eigen::AngleAxisd(a * b.transpose()).angle() / kDeg;
}

// stdDev: (fx, fy, cx, cy) standard deviations reported by the calibration
// for each camera; errors must lie within 4 of them (plus a floor).
void expectNearTruth(const StereoRig& got, const std::array<double, 4>& sdL,
                     const std::array<double, 4>& sdR) {
  const StereoRig truth = truthRig();
  for (const auto& [g, t, sd] :
       {std::tuple{&got.left, &truth.left, &sdL}, std::tuple{&got.right, &truth.right, &sdR}}) {
    EXPECT_NEAR(g->K(0, 0), t->K(0, 0), 4 * (*sd)[0] + 0.5);
    EXPECT_NEAR(g->K(1, 1), t->K(1, 1), 4 * (*sd)[1] + 0.5);
    EXPECT_NEAR(g->K(0, 2), t->K(0, 2), 4 * (*sd)[2] + 0.5);
    EXPECT_NEAR(g->K(1, 2), t->K(1, 2), 4 * (*sd)[3] + 0.5);
    EXPECT_LT((*sd)[0], 0.005 * t->K(0, 0)) << "focal length to 0.5 %";
    // K and the distortion trade off; the ray -> pixel mapping they make
    // together must agree over the image, up to the principal point's shift.
    std::vector<Eigen::Vector2d> diff;
    Eigen::Vector2d mean = Eigen::Vector2d::Zero();
    for (double v = 24; v <= 456; v += 24) {
      for (double u = 32; u <= 608; u += 32) {
        const Eigen::Vector2d xy = pixelToNormalized(*t, {u, v});
        diff.push_back(normalizedToPixel(*g, xy) - Eigen::Vector2d(u, v));
        mean += diff.back();
      }
    }
    mean /= double(diff.size());
    double worst = 0;
    for (const auto& d : diff) worst = std::max(worst, (d - mean).norm());
    EXPECT_LT(worst, 0.5) << "ray -> pixel mapping differs by up to " << worst << " px beyond a shift";
  }
  // The relative rotation is as good as the principal points (1 px ~ 0.1 deg).
  EXPECT_LT(rotationAngleDeg(got.rightFromLeft.R, truth.rightFromLeft.R), 0.3);
  EXPECT_NEAR(got.rightFromLeft.t.norm() / truth.rightFromLeft.t.norm(), 1.0, 0.01);
  EXPECT_LT(
      std::acos(std::min(1.0, got.rightFromLeft.t.normalized().dot(truth.rightFromLeft.t.normalized()))) /
          kDeg,
      0.5);
}

using test::CliRun;

class StereoCalibrateCli : public ::testing::Test {
 protected:
  void SetUp() override {
    const char* bin = std::getenv("STRAND_BINARY");
    ASSERT_NE(bin, nullptr);
    binary_ = bin;
    dir_ = fs::temp_directory_path() / ("strand_cstereo_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_ / "l");
    fs::create_directories(dir_ / "r");
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  void writePair(std::size_t i, const cv::Mat& l, const cv::Mat& r) const {
    char name[32];
    std::snprintf(name, sizeof name, "%02zu.png", i);
    cv::imwrite(path(std::string("l/") + name), l);
    cv::imwrite(path(std::string("r/") + name), r);
  }
  CliRun run(const std::string& args) const { return test::runCommand(binary_ + " " + args, dir_); }
  void expectBadInput(const std::string& args, const std::string& mention) const {
    const CliRun r = run(args);
    EXPECT_EQ(r.code, 2) << args << "\n" << r.out << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << "one-line error: " << r.err;
    EXPECT_NE(r.err.find(mention), std::string::npos)
        << "error should mention '" << mention << "': " << r.err;
  }
  std::string binary_;
  fs::path dir_;
};

// The renderer and the detector agree: corners land where the model
// projects them, without bias.
void expectDetectionsMatchProjections() {
  const StereoRig t = truthRig();
  const auto poses = boardPoses();
  double worstRms = 0, worstBias = 0;
  for (std::size_t i = 0; i < poses.size(); ++i) {
    for (const auto& [img, view] :
         {std::pair{&images().left[i], leftView(t)}, std::pair{&images().right[i], rightView(t)}}) {
      std::vector<Eigen::Vector2d> found;
      std::string why;
      ASSERT_TRUE(detectPattern(*img, board(), &found, &why)) << why;
      const auto pts = patternPoints(board());
      double ss = 0;
      Eigen::Vector2d bias = Eigen::Vector2d::Zero();
      for (std::size_t k = 0; k < pts.size(); ++k) {
        const Eigen::Vector2d e = found[k] - projectPixel(view, poses[i].R * pts[k] + poses[i].t);
        ss += e.squaredNorm();
        bias += e;
      }
      worstRms = std::max(worstRms, std::sqrt(ss / double(pts.size())));
      worstBias = std::max(worstBias, bias.norm() / double(pts.size()));
    }
  }
  std::printf("corner detection on rendered boards: worst per-view RMS %.3f px, worst mean offset %.3f px\n",
              worstRms, worstBias);
  EXPECT_LT(worstRms, 0.3);
  EXPECT_LT(worstBias, 0.05);
}

}  // namespace

TEST(StereoCalibrate, RecoversTheRigFromRenderedChessboards) {
  const Images& im = images();
  expectDetectionsMatchProjections();
  const StereoCalibrationResult res = calibrateStereo(im.left, im.right, im.names, im.names, board());
  const StereoRig truth = truthRig();
  std::printf(
      "stereo calibration: %d views, overall RMS %.4f px; fx %.2f/%.2f (truth 610/595), cx,cy %.2f,%.2f / "
      "%.2f,%.2f (truth 322,236 / 315,244); R error %.3f deg; |T| %.3f mm (truth %.3f)\n",
      res.usedViews, res.rms, res.rig.left.K(0, 0), res.rig.right.K(0, 0), res.rig.left.K(0, 2),
      res.rig.left.K(1, 2), res.rig.right.K(0, 2), res.rig.right.K(1, 2),
      rotationAngleDeg(res.rig.rightFromLeft.R, truth.rightFromLeft.R), res.rig.rightFromLeft.t.norm(),
      truth.rightFromLeft.t.norm());
  EXPECT_EQ(res.usedViews, static_cast<int>(im.left.size()));
  EXPECT_LT(res.rms, 0.3);
  for (const auto& v : res.views) {
    EXPECT_TRUE(v.used) << v.left << ": " << v.reason;
    EXPECT_GT(v.rmsLeft, 0);
    EXPECT_LT(v.rmsLeft, 0.5);
    EXPECT_LT(v.rmsRight, 0.5);
  }
  expectNearTruth(res.rig, res.stdLeft, res.stdRight);
  // Rectification is filled and consistent: P2's baseline term is -f |T|.
  EXPECT_NEAR(-res.rig.P2(0, 3) / res.rig.P2(0, 0), res.rig.rightFromLeft.t.norm(), 1.0);
  EXPECT_NEAR(res.rig.Q(3, 2), 1.0 / res.rig.rightFromLeft.t.norm(), 1e-3);
  // F agrees with the model's F for these intrinsics and extrinsics.
  const Eigen::Matrix3d F = fundamentalMatrix(res.rig.left, res.rig.right, res.rig.rightFromLeft);
  const Eigen::Matrix3d G = res.rig.F / res.rig.F.norm();
  EXPECT_LT(std::min((F - G).norm(), (F + G).norm()), 1e-6);
}

TEST(StereoCalibrate, TooFewDetectionsAndDegenerateViewsAreErrors) {
  const Images& im = images();
  const cv::Mat blank(480, 640, CV_8UC1, cv::Scalar(128));
  // Two usable pairs and two blank ones.
  std::vector<cv::Mat> l{im.left[0], im.left[1], blank, im.left[2]},
      r{im.right[0], im.right[1], im.right[2], blank};
  std::vector<std::string> names{"a", "b", "c", "d"};
  try {
    calibrateStereo(l, r, names, names, board());
    FAIL() << "expected an error";
  } catch (const Error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("too few pattern detections: 2 usable pairs of 4"), std::string::npos) << what;
    EXPECT_NE(what.find("left: chessboard 9x6 not found"), std::string::npos) << what;
    EXPECT_NE(what.find("right: chessboard 9x6 not found"), std::string::npos) << what;
  }
  // The same view three times: the focal length is not determined.
  std::vector<cv::Mat> same{im.left[0], im.left[0], im.left[0]}, sameR{im.right[0], im.right[0], im.right[0]};
  try {
    calibrateStereo(same, sameR, {"a", "b", "c"}, {"a", "b", "c"}, board());
    FAIL() << "expected an error";
  } catch (const Error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("ill-conditioned"), std::string::npos) << what;
    std::printf("identical views: %s\n", what.c_str());
  }
  EXPECT_THROW(calibrateStereo({im.left[0]}, {}, {"a"}, {}, board()), Error);
  // Pairs of different sizes are rejected with the reason.
  cv::Mat small;
  cv::resize(im.left[3], small, {320, 240});
  try {
    calibrateStereo({im.left[0], small, im.left[1]}, {im.right[0], im.right[3], im.right[1]}, {"a", "b", "c"},
                    {"a", "b", "c"}, board());
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("differ in size"), std::string::npos) << e.what();
  }
}

TEST(StereoCalibrate, MaxViewErrorRejectsAndReports) {
  const Images& im = images();
  StereoCalibrationOptions o;
  o.maxViewError = 1e-3;  // below any real view: all but none survive -> error naming the limit
  try {
    calibrateStereo(im.left, im.right, im.names, im.names, board(), o);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("over the limit"), std::string::npos) << e.what();
  }
  o.maxViewError = 5.0;  // above every view: nothing dropped
  const auto res = calibrateStereo(im.left, im.right, im.names, im.names, board(), o);
  EXPECT_EQ(res.usedViews, static_cast<int>(im.left.size()));
}

TEST_F(StereoCalibrateCli, WritesRigAndReportsViews) {
  const Images& im = images();
  for (std::size_t i = 0; i < im.left.size(); ++i) writePair(i, im.left[i], im.right[i]);
  writePair(im.left.size(), cv::Mat(480, 640, CV_8UC1, cv::Scalar(90)), im.right[0]);  // a rejected pair
  const CliRun r = run("calibrate-stereo --left '" + path("l/*.png") + "' --right '" + path("r/*.png") +
                       "' --board 9x6 --square 25 --out " + path("rig.yml"));
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("11 image pairs, 10 used, 1 rejected"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("rejected: " + path("l/10.png")), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("left: chessboard 9x6 not found"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("overall RMS reprojection error"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find(path("l/09.png")), std::string::npos) << "per-view lines name the images: " << r.out;
  // The file holds what the library computes from the same images.
  const StereoRig rig = readRig(path("rig.yml"));
  const Images& ims = images();
  const auto lib = calibrateStereo(ims.left, ims.right, ims.names, ims.names, board());
  EXPECT_LT((rig.left.K - lib.rig.left.K).norm(), 1e-9);
  EXPECT_LT((rig.rightFromLeft.t - lib.rig.rightFromLeft.t).norm(), 1e-9);
  EXPECT_LT((rig.Q - lib.rig.Q).norm(), 1e-9);
  EXPECT_EQ(rig.left.width, 640);
  std::fputs(r.out.c_str(), stdout);
}

// --fix-k3 and --zero-tangent hold their terms at exactly zero in the
// written rig (free, the same views give non-zero values); a good
// calibration draws no plausibility warning.
TEST_F(StereoCalibrateCli, FixK3AndZeroTangentHoldTheirTermsAtZero) {
  const Images& im = images();
  for (std::size_t i = 0; i < im.left.size(); ++i) writePair(i, im.left[i], im.right[i]);
  const std::string base = "calibrate-stereo --left '" + path("l/*.png") + "' --right '" + path("r/*.png") +
                           "' --board 9x6 --square 25 --out ";
  const CliRun free = run(base + path("free.yml"));
  ASSERT_EQ(free.code, 0) << free.out << free.err;
  EXPECT_EQ(free.err.find("implausible"), std::string::npos) << free.err;
  const CliRun fixed = run(base + path("fixed.yml") + " --fix-k3 --zero-tangent --json");
  ASSERT_EQ(fixed.code, 0) << fixed.out << fixed.err;
  EXPECT_EQ(fixed.err.find("implausible"), std::string::npos) << fixed.err;
  const io::Json report = io::Json::parse(fixed.out);
  EXPECT_EQ(report["used"], 10);
  EXPECT_TRUE(report["warnings"].is_array() && report["warnings"].empty()) << fixed.out;
  EXPECT_EQ(report["left"]["distortion"][4], 0.0);
  EXPECT_EQ(report["flags"]["fix_k3"], true);
  const StereoRig f = readRig(path("free.yml")), x = readRig(path("fixed.yml"));
  for (const auto& [freeCam, fixedCam] : {std::pair{&f.left, &x.left}, std::pair{&f.right, &x.right}}) {
    EXPECT_NE(freeCam->distortion[4], 0.0);
    EXPECT_NE(freeCam->distortion[2], 0.0);
    EXPECT_EQ(fixedCam->distortion[4], 0.0);
    EXPECT_EQ(fixedCam->distortion[2], 0.0);
    EXPECT_EQ(fixedCam->distortion[3], 0.0);
    EXPECT_NE(fixedCam->distortion[0], 0.0);  // k1, k2 still estimated
    EXPECT_NE(fixedCam->distortion[1], 0.0);
  }
  std::printf("free k3: left %.5f, right %.5f; with --fix-k3: %g, %g\n", f.left.distortion[4],
              f.right.distortion[4], x.left.distortion[4], x.right.distortion[4]);
}

TEST_F(StereoCalibrateCli, BadInputIsAOneLineError) {
  const Images& im = images();
  for (std::size_t i = 0; i < 2; ++i) writePair(i, im.left[i], im.right[i]);
  const std::string lr = " --left '" + path("l/*.png") + "' --right '" + path("r/*.png") + "'";
  expectBadInput("calibrate-stereo" + lr + " --board 9x6 --square 25 --out " + path("rig.yml"),
                 "too few pattern detections");
  expectBadInput("calibrate-stereo" + lr + " --square 25 --out " + path("rig.yml"), "--board");
  expectBadInput("calibrate-stereo" + lr + " --board 9by6 --square 25 --out " + path("rig.yml"), "WxH");
  expectBadInput("calibrate-stereo" + lr + " --board 9x6 --square -1 --out " + path("rig.yml"), "--square");
  expectBadInput("calibrate-stereo" + lr + " --board 9x6 --square 25 --pattern dots --out " + path("rig.yml"),
                 "chessboard or circles");
  expectBadInput("calibrate-stereo --left '" + path("none/*.png") + "' --right '" + path("r/*.png") +
                     "' --board 9x6 --square 25 --out " + path("rig.yml"),
                 "no files match");
  expectBadInput("calibrate-stereo --left '" + path("l/00.png") + "' --right '" + path("r/*.png") +
                     "' --board 9x6 --square 25 --out " + path("rig.yml"),
                 "--left matches 1 files but --right matches 2");
}
