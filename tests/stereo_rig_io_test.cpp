// Calibration files: round trips, OpenCV's names, and every kind of
// malformed or incomplete file failing with Error(Io) naming the field.
#include <gtest/gtest.h>

#include <unistd.h>
#include <Eigen/Geometry>
#include <filesystem>
#include <fstream>
#include <opencv2/core.hpp>
#include <sstream>

#include "strand/error.hpp"
#include "strand/eval/synthetic_target.hpp"
#include "strand/geometry/camera_model.hpp"
#include "strand/geometry/rig_io.hpp"

using namespace strand;
using namespace strand::geometry;
namespace fs = std::filesystem;

namespace {

class StereoRigIo : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("strand_rigio_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
    rig_.left.K << 812.5, 0.25, 321.75, 0, 810.125, 243.5, 0, 0, 1;
    rig_.left.distortion = {-0.1234567890123, 0.0456, 0.00123, -0.00045, 0.0012};
    rig_.right.K << 805.0, 0, 318.0, 0, 806.5, 239.0, 0, 0, 1;
    rig_.right.distortion = {-0.11, 0.04, 0.0, 0.0, 0.0};
    rig_.left.width = rig_.right.width = 640;
    rig_.left.height = rig_.right.height = 480;
    rig_.rightFromLeft = eval::lookAt(Eigen::Vector3d(120.123456789, 1.5, -2.25), Eigen::Vector3d(0, 0, 900));
    updateEpipolar(rig_);
    rig_.R1 = Eigen::AngleAxisd(0.01, Eigen::Vector3d::UnitY()).toRotationMatrix();
    rig_.R2 = Eigen::AngleAxisd(-0.02, Eigen::Vector3d::UnitY()).toRotationMatrix();
    rig_.P1 << 800, 0, 320, 0, 0, 800, 240, 0, 0, 0, 1, 0;
    rig_.P2 << 800, 0, 320, -96000, 0, 800, 240, 0, 0, 0, 1, 0;
    rig_.Q << 1, 0, 0, -320, 0, 1, 0, -240, 0, 0, 0, 800, 0, 0, 1.0 / 120, 0;
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  std::string write(const std::string& name, const std::string& text) const {
    std::ofstream(path(name)) << text;
    return path(name);
  }
  std::string slurp(const std::string& p) const {
    std::ifstream in(p);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  }
  // Expects readRig/readCamera/readMirror(p) to fail with Io mentioning `mention`.
  template <typename F>
  void expectIo(F read, const std::string& p, const std::string& mention) const {
    try {
      read(p);
      ADD_FAILURE() << "expected an Io error mentioning '" << mention << "'";
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), ErrorCode::Io) << e.what();
      EXPECT_NE(std::string(e.what()).find(mention), std::string::npos) << e.what();
    }
  }
  fs::path dir_;
  StereoRig rig_;
};

// Removes the YAML entry `name: ...` (a matrix block or a scalar line).
std::string withoutField(const std::string& yaml, const std::string& name) {
  std::istringstream in(yaml);
  std::string line, out;
  bool skipping = false;
  while (std::getline(in, line)) {
    if (line.rfind(name + ":", 0) == 0) {
      skipping = true;
      continue;
    }
    if (skipping && !line.empty() && line[0] == ' ') continue;
    skipping = false;
    out += line + "\n";
  }
  return out;
}

}  // namespace

TEST_F(StereoRigIo, RigRoundTripIsExact) {
  writeRig(path("rig.yml"), rig_);
  const StereoRig back = readRig(path("rig.yml"));
  EXPECT_EQ(back.left.width, 640);
  EXPECT_EQ(back.right.height, 480);
  EXPECT_LT((back.left.K - rig_.left.K).norm(), 1e-14 * rig_.left.K.norm());
  EXPECT_LT((back.right.K - rig_.right.K).norm(), 1e-14 * rig_.right.K.norm());
  for (int i = 0; i < 5; ++i) {
    EXPECT_DOUBLE_EQ(back.left.distortion[std::size_t(i)], rig_.left.distortion[std::size_t(i)]);
    EXPECT_DOUBLE_EQ(back.right.distortion[std::size_t(i)], rig_.right.distortion[std::size_t(i)]);
  }
  EXPECT_LT((back.rightFromLeft.R - rig_.rightFromLeft.R).norm(), 1e-15);
  EXPECT_LT((back.rightFromLeft.t - rig_.rightFromLeft.t).norm(), 1e-13);
  EXPECT_LT((back.E - rig_.E).norm(), 1e-13 * rig_.E.norm());
  EXPECT_LT((back.F - rig_.F).norm(), 1e-15);
  EXPECT_LT((back.P2 - rig_.P2).norm(), 1e-9);
  EXPECT_LT((back.Q - rig_.Q).norm(), 1e-12);
  EXPECT_LT((back.R1 - rig_.R1).norm(), 1e-15);
}

TEST_F(StereoRigIo, UsesOpenCvStereoNames) {
  writeRig(path("rig.yml"), rig_);
  cv::FileStorage fs(path("rig.yml"), cv::FileStorage::READ);
  ASSERT_TRUE(fs.isOpened());
  for (const char* name : {"K1", "D1", "K2", "D2", "R", "T", "E", "F", "R1", "R2", "P1", "P2", "Q"}) {
    cv::Mat m;
    fs[name] >> m;
    EXPECT_FALSE(m.empty()) << name;
  }
  cv::Mat T;
  fs["T"] >> T;
  EXPECT_EQ(T.rows, 3);
  EXPECT_EQ(T.cols, 1);
  EXPECT_EQ(static_cast<int>(fs["image_width"]), 640);
  EXPECT_EQ(static_cast<int>(fs["image_height"]), 480);
}

TEST_F(StereoRigIo, EveryMissingFieldIsNamed) {
  writeRig(path("rig.yml"), rig_);
  const std::string full = slurp(path("rig.yml"));
  for (const char* name : {"image_width", "image_height", "K1", "D1", "K2", "D2", "R", "T", "E", "F", "R1",
                           "R2", "P1", "P2", "Q"}) {
    const std::string p = write(std::string("no_") + name + ".yml", withoutField(full, name));
    expectIo([](const std::string& f) { readRig(f); }, p, std::string("'") + name + "'");
  }
}

TEST_F(StereoRigIo, BadShapesValuesAndSyntaxAreErrors) {
  writeRig(path("rig.yml"), rig_);
  const std::string full = slurp(path("rig.yml"));
  auto readR = [](const std::string& f) { readRig(f); };
  // A 2x2 K1.
  std::string bad = withoutField(full, "K1") +
                    "K1: !!opencv-matrix\n   rows: 2\n   cols: 2\n   dt: d\n   data: [ 1., 0., 0., 1. ]\n";
  expectIo(readR, write("k2x2.yml", bad), "'K1': expected 3x3, got 2x2");
  // A non-finite T.
  bad = withoutField(full, "T") +
        "T: !!opencv-matrix\n   rows: 3\n   cols: 1\n   dt: d\n   data: [ .nan, 0., 0. ]\n";
  expectIo(readR, write("tnan.yml", bad), "'T': contains a non-finite value");
  // A scalar where a matrix belongs.
  expectIo(readR, write("rscalar.yml", withoutField(full, "R") + "R: 3\n"), "'R': not a matrix");
  // Singular K (fx = 0).
  StereoRig singular = rig_;
  singular.left.K(0, 0) = 0;
  writeRig(path("singular.yml"), singular);
  expectIo(readR, path("singular.yml"), "singular");
  // R that is not a rotation, zero baseline.
  StereoRig notRot = rig_;
  notRot.rightFromLeft.R(0, 1) += 0.1;
  writeRig(path("notrot.yml"), notRot);
  expectIo(readR, path("notrot.yml"), "'R'");
  StereoRig zeroT = rig_;
  zeroT.rightFromLeft.t.setZero();
  writeRig(path("zerot.yml"), zeroT);
  expectIo(readR, path("zerot.yml"), "zero baseline");
  // Unsupported distortion terms.
  bad =
      withoutField(full, "D1") +
      "D1: !!opencv-matrix\n   rows: 1\n   cols: 8\n   dt: d\n   data: [ 0., 0., 0., 0., 0., 0.5, 0., 0. ]\n";
  expectIo(readR, write("rational.yml", bad), "only k1, k2, p1, p2, k3");
  // Malformed syntax, an empty file, not a map, a missing file.
  expectIo(readR, write("garbage.yml", "%YAML:1.0\nK1: [ 1, 2\n  : : ::\n"), "malformed calibration file");
  expectIo(readR, write("text.yml", "hello world\n"), "malformed calibration file");
  expectIo(readR, write("empty.yml", ""), "file is empty");
  expectIo(readR, write("list.yml", "%YAML:1.0\n- 1\n- 2\n"), "no top-level map");
  expectIo(readR, write("truncated.yml", full.substr(0, full.size() / 2)), "'");
  expectIo(readR, path("does_not_exist.yml"), "no such file");
}

TEST_F(StereoRigIo, UnwritableOrIncompleteRigsAreErrors) {
  StereoRig noSize = rig_;
  noSize.left.width = noSize.right.width = 0;
  EXPECT_THROW(writeRig(path("nosize.yml"), noSize), Error);
  StereoRig mixed = rig_;
  mixed.right.width = 800;
  EXPECT_THROW(writeRig(path("mixed.yml"), mixed), Error);
  try {
    writeRig(path("no_such_dir/rig.yml"), rig_);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::Io);
  }
}

TEST_F(StereoRigIo, CameraFilesInThreeSpellings) {
  writeCamera(path("cam.yml"), rig_.left);
  const Intrinsics a = readCamera(path("cam.yml"));
  EXPECT_LT((a.K - rig_.left.K).norm(), 1e-12);
  EXPECT_EQ(a.width, 640);
  // OpenCV's calibration sample spelling.
  const std::string sample =
      "%YAML:1.0\nimage_width: 1920\nimage_height: 1080\ncamera_matrix: !!opencv-matrix\n   rows: 3\n   "
      "cols: 3\n"
      "   dt: d\n   data: [ 8530., 0., 960., 0., 8530., 540., 0., 0., 1. ]\ndistortion_coefficients: "
      "!!opencv-matrix\n"
      "   rows: 5\n   cols: 1\n   dt: d\n   data: [ 0., 0., 0., 0., 0. ]\n";
  const Intrinsics b = readCamera(write("sample.yml", sample));
  EXPECT_EQ(b.K(0, 0), 8530);
  EXPECT_EQ(b.height, 1080);
  // A rig file is a camera file (its left camera).
  writeRig(path("rig.yml"), rig_);
  EXPECT_LT((readCamera(path("rig.yml")).K - rig_.left.K).norm(), 1e-12);
  // Incomplete.
  expectIo([](const std::string& f) { readCamera(f); }, write("nok.yml", "%YAML:1.0\nimage_width: 640\n"),
           "'K'");
  expectIo([](const std::string& f) { readCamera(f); },
           write("nod.yml", withoutField(slurp(path("cam.yml")), "D")), "'D'");
}

TEST_F(StereoRigIo, MirrorFileRoundTripAndConsistency) {
  MirrorFile m;
  m.params = mirrorParamsFromPlane(Eigen::Vector3d(0.70710678, 0.01, 0.70710678).normalized(), 4242.6);
  m.rmsDirect = 0.11;
  m.rmsMirror = 0.13;
  m.iterations = 7;
  m.converged = true;
  writeMirror(path("mirror.yml"), m);
  cv::FileStorage fs(path("mirror.yml"), cv::FileStorage::READ);
  cv::Mat n, G;
  fs["mirror_normal"] >> n;
  fs["G"] >> G;
  EXPECT_EQ(n.rows, 3);
  EXPECT_EQ(n.cols, 1);
  EXPECT_EQ(G.rows, 4);
  EXPECT_EQ(G.cols, 4);
  EXPECT_NEAR(static_cast<double>(fs["mirror_distance"]), 4242.6, 1e-9);
  fs.release();
  const MirrorFile back = readMirror(path("mirror.yml"));
  EXPECT_NEAR(back.params.theta, m.params.theta, 1e-14);
  EXPECT_NEAR(back.params.phi, m.params.phi, 1e-14);
  EXPECT_NEAR(back.params.r, m.params.r, 1e-9);
  EXPECT_TRUE(back.converged);
  EXPECT_EQ(back.iterations, 7);
  // G that disagrees with n and d, a non-unit normal, a missing field.
  const std::string full = slurp(path("mirror.yml"));
  std::string bad = withoutField(full, "mirror_distance") + "mirror_distance: 3000.\n";
  expectIo([](const std::string& f) { readMirror(f); }, write("badg.yml", bad), "'G'");
  bad = withoutField(full, "mirror_distance") + "mirror_distance: -1.\n";
  expectIo([](const std::string& f) { readMirror(f); }, write("negd.yml", bad), "'mirror_distance'");
  expectIo([](const std::string& f) { readMirror(f); }, write("non.yml", withoutField(full, "mirror_normal")),
           "'mirror_normal'");
}
