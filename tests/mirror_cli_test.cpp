// `strand calibrate-mirror` end to end on a rendered catadioptric frame at
// the thesis' geometry: a circle grid seen directly (left half) and in the
// mirror (right half) of one 1920x1080 image.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>
#include <Eigen/Dense>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

#include "strand/eval/synthetic_target.hpp"
#include "strand/geometry/mirror_calibration.hpp"
#include "strand/geometry/mirror_side.hpp"
#include "strand/geometry/rig_io.hpp"
#include "strand/io/json.hpp"

using namespace strand;
using namespace strand::geometry;
namespace fs = std::filesystem;

namespace {

constexpr double kDeg = M_PI / 180;

struct Frame {
  Intrinsics camera;
  MirrorParams truth{0.8 * kDeg, 44.3 * kDeg, 3000 * std::sqrt(2.0) * 0.985};
  PatternSpec grid;
  cv::Mat image, directOnly;
};

// The grid stands across the mirror ~0.3 m in front of it (both views see
// it at ~45 deg); the mirror view is drawn through the virtual camera.
const Frame& frame() {
  static const Frame f = [] {
    Frame fr;
    fr.camera.K << 8530, 0, 960, 0, 8530, 540, 0, 0, 1;
    fr.camera.width = 1920;
    fr.camera.height = 1080;
    fr.grid.kind = PatternKind::Circles;
    fr.grid.grid = {8, 6};
    fr.grid.spacing = 30;
    const Eigen::Vector3d n = mirrorNormal(fr.truth);
    const Eigen::Vector3d ray = Eigen::Vector3d(std::tan(-1.6 * kDeg), 0.002, 1).normalized();
    const Eigen::Vector3d centre = ray * ((fr.truth.r - 300) / n.dot(ray));
    const Eigen::Vector3d ex = (n - Eigen::Vector3d::UnitY() * n.y()).normalized(),
                          ey = Eigen::Vector3d::UnitY();
    Pose p;
    p.R << ex, ey, ex.cross(ey);
    p.R = p.R * Eigen::AngleAxisd(6 * kDeg, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    p.t = centre - p.R * Eigen::Vector3d(105, 75, 0);
    fr.image = cv::Mat(1080, 1920, CV_8UC1, cv::Scalar(100));
    eval::drawTarget(fr.image, View{fr.camera, Pose{}}, fr.grid, p, cv::Rect(0, 0, 960, 1080), 2);
    fr.directOnly = fr.image.clone();
    eval::drawTarget(fr.image, virtualView(fr.camera, fr.truth), fr.grid, p, cv::Rect(960, 0, 960, 1080), 2);
    return fr;
  }();
  return f;
}

class MirrorCalibrateCli : public ::testing::Test {
 protected:
  void SetUp() override {
    const char* bin = std::getenv("STRAND_BINARY");
    ASSERT_NE(bin, nullptr);
    binary_ = bin;
    dir_ = fs::temp_directory_path() / ("strand_cmirror_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
    cv::imwrite(path("frame.png"), frame().image);
    writeCamera(path("cam.yml"), frame().camera);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  int run(const std::string& args, std::string* out, std::string* err) const {
    const int status =
        std::system((binary_ + " " + args + " >" + path("o.txt") + " 2>" + path("e.txt")).c_str());
    std::ifstream o(path("o.txt")), e(path("e.txt"));
    std::stringstream so, se;
    so << o.rdbuf();
    se << e.rdbuf();
    *out = so.str();
    *err = se.str();
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }
  void expectBadInput(const std::string& args, const std::string& mention) const {
    std::string out, err;
    EXPECT_EQ(run(args, &out, &err), 2) << args << "\n" << out << err;
    EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << "one-line error: " << err;
    EXPECT_NE(err.find(mention), std::string::npos) << "error should mention '" << mention << "': " << err;
  }
  std::string binary_;
  fs::path dir_;
};

double angleDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b)) / kDeg;
}

}  // namespace

TEST_F(MirrorCalibrateCli, RecoversTheMirrorFromOneFrame) {
  const Frame& f = frame();
  for (const std::string extra : {" --nominal-distance 4.2426", ""}) {
    std::string out, err;
    const int code = run("calibrate-mirror --image " + path("frame.png") + " --camera " + path("cam.yml") +
                             " --grid 8x6 --spacing 30 --out " + path("mirror.yml") + extra,
                         &out, &err);
    ASSERT_EQ(code, 0) << out << err;
    EXPECT_NE(out.find("converged"), std::string::npos) << out;
    EXPECT_NE(out.find(extra.empty() ? "closed form" : "nominal"), std::string::npos) << out;
    std::fputs(out.c_str(), stdout);
    const MirrorFile m = readMirror(path("mirror.yml"));
    EXPECT_TRUE(m.converged);
    const double nErr = angleDeg(mirrorNormal(m.params), mirrorNormal(f.truth));
    const double dErr = std::abs(m.params.r - f.truth.r) / f.truth.r;
    std::printf(
        "calibrate-mirror on a rendered frame: n error %.4f deg, d error %.4f %%, residual %.3f / %.3f px\n",
        nErr, 100 * dErr, m.rmsDirect, m.rmsMirror);
    EXPECT_LT(nErr, 0.1);
    EXPECT_LT(dErr, 0.001);
    EXPECT_LT(m.rmsMirror, 0.2);
  }
}

// --json: the same calibration as one object that a program reads, and the
// file written as without it.
TEST_F(MirrorCalibrateCli, JsonCarriesTheResult) {
  const Frame& f = frame();
  std::string out, err;
  ASSERT_EQ(run("calibrate-mirror --json --image " + path("frame.png") + " --camera " + path("cam.yml") +
                    " --grid 8x6 --spacing 30 --out " + path("mirror.yml"),
                &out, &err),
            0)
      << out << err;
  const strand::io::Json j = strand::io::Json::parse(out, nullptr, false);
  ASSERT_FALSE(j.is_discarded()) << out;
  EXPECT_TRUE(j.at("converged").get<bool>());
  EXPECT_EQ(j.at("out"), path("mirror.yml"));
  const MirrorFile m = readMirror(path("mirror.yml"));
  EXPECT_NEAR(j.at("mirror").at("theta_deg").get<double>(), m.params.theta / kDeg, 1e-9);
  EXPECT_NEAR(j.at("mirror").at("phi_deg").get<double>(), m.params.phi / kDeg, 1e-9);
  EXPECT_NEAR(j.at("residual_px").at("mirror").get<double>(), m.rmsMirror, 1e-9);
  // The mirror image is farther than the pattern itself.
  EXPECT_LT(j.at("pattern_distance_mm").at("direct").get<double>(),
            j.at("pattern_distance_mm").at("mirror").get<double>());
  EXPECT_LT(angleDeg(mirrorNormal(m.params), mirrorNormal(f.truth)), 0.1);
}

TEST_F(MirrorCalibrateCli, BadInputIsAOneLineError) {
  const std::string base =
      "calibrate-mirror --camera " + path("cam.yml") + " --grid 8x6 --spacing 30 --out " + path("mirror.yml");
  cv::imwrite(path("direct_only.png"), frame().directOnly);
  expectBadInput(base + " --image " + path("direct_only.png"), "too few pattern detections");
  expectBadInput(base + " --image " + path("frame.png") + " --mirror-region 900,0,1020,1080", "overlap");
  std::ofstream(path("nok.yml")) << "%YAML:1.0\nimage_width: 1920\nimage_height: 1080\n";
  expectBadInput("calibrate-mirror --camera " + path("nok.yml") + " --image " + path("frame.png") +
                     " --grid 8x6 --spacing 30 --out " + path("m.yml"),
                 "'K'");
  expectBadInput(base + " --image " + path("frame.png") + " --nominal-phi 40", "--nominal-distance");
  expectBadInput(base + " --image " + path("missing.png"), "no such file");
}

// The frame has the mirror on the right: told it is on the left, the
// command finds the "mirror" pattern nearer than the "direct" one, which a
// mirror image never is, and says which side it should be.
TEST_F(MirrorCalibrateCli, WrongMirrorSideIsDetected) {
  const std::string base = "calibrate-mirror --camera " + path("cam.yml") + " --image " + path("frame.png") +
                           " --grid 8x6 --spacing 30 --out " + path("mirror.yml");
  expectBadInput(base + " --mirror-side left", "try --mirror-side right");
  expectBadInput(base + " --mirror-side left", "farther");
  expectBadInput(base + " --direct-region 960,0,960,1080 --mirror-region 0,0,960,1080",
                 "swap --direct-region and --mirror-region");
  EXPECT_FALSE(fs::exists(path("mirror.yml")));
  std::string out, err;
  ASSERT_EQ(run(base + " --mirror-side right", &out, &err), 0) << out << err;
  EXPECT_NE(out.find("sides agree"), std::string::npos) << out;
}

TEST_F(MirrorCalibrateCli, EmptyDetectionNamesPatternGridAndRegion) {
  cv::imwrite(path("direct_only.png"), frame().directOnly);
  const std::string base = "calibrate-mirror --camera " + path("cam.yml") + " --image " +
                           path("direct_only.png") + " --grid 8x6 --spacing 30 --out " + path("mirror.yml");
  expectBadInput(base, "mirror region 960,0,960,1080: too few pattern detections: no circles 8x6 grid found");
  // With the sides swapped the direct region is the empty one, and the
  // pattern is in the other region.
  expectBadInput(base + " --mirror-side left", "direct region 960,0,960,1080");
  expectBadInput(base + " --mirror-side left", "found in the mirror region 0,0,960,1080");
  expectBadInput(base + " --mirror-side left", "try --mirror-side right");
}

TEST(MirrorSide, TheMirrorViewIsTheFartherOne) {
  const Frame& f = frame();
  const ViewRegions regions = defaultRegions(f.image.size(), true);
  const SplitFrame split = splitCatadioptric(f.image, regions);
  std::vector<Eigen::Vector2d> direct, mirrored;
  std::string why;
  ASSERT_TRUE(detectPattern(split.direct, f.grid, &direct, &why)) << why;
  ASSERT_TRUE(detectPattern(split.mirror, f.grid, &mirrored, &why)) << why;
  for (auto& p : direct) p = directToFrame(split, p);
  for (auto& p : mirrored) p = mirrorToFrame(split, p);
  const MirrorSideCheck right = checkMirrorSide(f.camera, f.grid, direct, mirrored);
  const MirrorSideCheck swapped = checkMirrorSide(f.camera, f.grid, mirrored, direct);
  std::printf("pattern distance: direct %.1f mm, mirror %.1f mm\n", right.directDistance,
              right.mirrorDistance);
  EXPECT_FALSE(right.swapped);
  EXPECT_TRUE(swapped.swapped);
  // |C - X'|^2 = |C - X|^2 + 4 a b with a, b the camera's and the pattern
  // centre's distances from the mirror plane.
  const Eigen::Vector3d n = mirrorNormal(f.truth);
  const double a = f.truth.r;  // the camera sits at the origin
  const double directTruth = right.directDistance;
  const Eigen::Vector3d ray = Eigen::Vector3d(std::tan(-1.6 * kDeg), 0.002, 1).normalized();
  const double b = f.truth.r - n.dot(ray * ((f.truth.r - 300) / n.dot(ray)));
  EXPECT_NEAR(right.mirrorDistance, std::sqrt(directTruth * directTruth + 4 * a * b),
              0.01 * right.mirrorDistance);
}
