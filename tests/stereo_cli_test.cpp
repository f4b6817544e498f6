// `strand rectify`, `strand triangulate` and the calibrate-stereo options
// end to end on a small synthetic rig (160x120): rectified rows agree on
// every backend present, triangulation recovers known points, bad CSV is a
// one-line error naming the line, --fix-k3 / --zero-tangent hold their
// terms at zero, and implausible coefficients are flagged.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>
#include <sstream>

#include "strand/eval/synthetic_target.hpp"
#include "strand/geometry/calibration_plausibility.hpp"
#include "strand/geometry/camera_model.hpp"
#include "strand/geometry/rig_io.hpp"
#include "strand/geometry/stereo_rectify.hpp"
#include "support/cli_fixture.hpp"

using namespace strand;
using namespace strand::geometry;

namespace {

constexpr double kDeg = M_PI / 180;
constexpr int kW = 160, kH = 120;

// 60 mm baseline, a few degrees of vergence, tilt and roll (raw rows
// disagree by pixels), mild barrel distortion; rectified by cv::stereoRectify.
StereoRig smallRig() {
  StereoRig rig;
  rig.left.K << 190, 0, 80.5, 0, 189, 59.0, 0, 0, 1;
  rig.left.distortion = {-0.12, 0.05, 0.0008, -0.0004, 0};
  rig.right.K << 194, 0, 78.0, 0, 193, 61.5, 0, 0, 1;
  rig.right.distortion = {-0.10, 0.04, -0.0005, 0.0006, 0};
  rig.left.width = rig.right.width = kW;
  rig.left.height = rig.right.height = kH;
  rig.rightFromLeft.R = (Eigen::AngleAxisd(-4 * kDeg, Eigen::Vector3d::UnitY()) *
                         Eigen::AngleAxisd(1.5 * kDeg, Eigen::Vector3d::UnitX()) *
                         Eigen::AngleAxisd(2 * kDeg, Eigen::Vector3d::UnitZ()))
                            .toRotationMatrix();
  rig.rightFromLeft.t = Eigen::Vector3d(-60, 1.0, 2.0);
  updateEpipolar(rig);
  rectifyRig(rig);
  return rig;
}

// Points in front of both cameras, spread over the view, 350..550 mm deep.
std::vector<Eigen::Vector3d> scenePoints() {
  std::vector<Eigen::Vector3d> out;
  for (int j = 0; j < 3; ++j)
    for (int i = 0; i < 4; ++i) {
      const double z = 350 + 50 * ((i + j) % 5);
      out.emplace_back((-0.10 + 0.11 * i) * z, (-0.16 + 0.16 * j) * z, z);
    }
  return out;
}

// Gaussian dots (sigma 1.2 px) at the points' distorted pixels.
cv::Mat renderDots(const View& view, const std::vector<Eigen::Vector3d>& points) {
  cv::Mat img(kH, kW, CV_32F, cv::Scalar(20));
  for (const auto& X : points) {
    const Eigen::Vector2d p = projectPixel(view, X);
    for (int y = 0; y < kH; ++y)
      for (int x = 0; x < kW; ++x) {
        const double d2 = (x - p.x()) * (x - p.x()) + (y - p.y()) * (y - p.y());
        if (d2 < 49) img.at<float>(y, x) += static_cast<float>(220 * std::exp(-d2 / (2 * 1.2 * 1.2)));
      }
  }
  cv::Mat out;
  img.convertTo(out, CV_8U);
  return out;
}

// Where a raw pixel lands in a rectified view (cv::undistortPoints with R, P).
Eigen::Vector2d rectifiedPixel(const Intrinsics& camera, const Eigen::Matrix3d& R,
                               const Eigen::Matrix<double, 3, 4>& P, const Eigen::Vector2d& uv) {
  const CvCamera c = toCv(camera);
  cv::Mat Rm, Pm;
  cv::eigen2cv(R, Rm);
  cv::eigen2cv(Eigen::Matrix3d(P.leftCols<3>()), Pm);
  std::vector<cv::Point2d> in{{uv.x(), uv.y()}}, out;
  cv::undistortPoints(in, out, c.K, c.D, Rm, Pm);
  return {out[0].x, out[0].y};
}

// Intensity centroid above the background in a 9x9 window around `near`.
Eigen::Vector2d centroid(const cv::Mat& grey, const Eigen::Vector2d& near) {
  const int cx = static_cast<int>(std::lround(near.x())), cy = static_cast<int>(std::lround(near.y()));
  double sw = 0, sx = 0, sy = 0;
  for (int y = cy - 4; y <= cy + 4; ++y)
    for (int x = cx - 4; x <= cx + 4; ++x) {
      if (x < 0 || y < 0 || x >= grey.cols || y >= grey.rows) continue;
      const double w = std::max(0.0, grey.at<uchar>(y, x) - 25.0);
      sw += w;
      sx += w * x;
      sy += w * y;
    }
  return sw > 0 ? Eigen::Vector2d(sx / sw, sy / sw) : Eigen::Vector2d(-1e9, -1e9);
}

std::vector<std::vector<double>> readCsv(const std::string& path, std::string* header) {
  std::ifstream in(path);
  std::getline(in, *header);
  std::vector<std::vector<double>> rows;
  std::string line;
  while (std::getline(in, line)) {
    std::vector<double> row;
    std::stringstream ss(line);
    std::string f;
    while (std::getline(ss, f, ',')) row.push_back(std::stod(f));
    rows.push_back(row);
  }
  return rows;
}

class StereoCli : public test::CliFixture {
 protected:
  StereoCli() : CliFixture("strand_stereo_cli_") {}
  void SetUp() override {
    CliFixture::SetUp();
    rig_ = smallRig();
    writeRig(path("rig.yml"), rig_);
  }
  StereoRig rig_;
};

}  // namespace

TEST_F(StereoCli, RectifiedRowsAgreeOnEveryBackend) {
  const auto points = scenePoints();
  const View left = leftView(rig_), right = rightView(rig_);
  cv::imwrite(path("L.png"), renderDots(left, points));
  cv::imwrite(path("R.png"), renderDots(right, points));
  // Raw rows disagree, so agreement after rectification is the command's doing.
  double rawWorst = 0;
  for (const auto& X : points)
    rawWorst = std::max(rawWorst, std::abs(projectPixel(left, X).y() - projectPixel(right, X).y()));
  ASSERT_GT(rawWorst, 3.0);
  for (const BackendKind kind : test::availableBackends()) {
    const std::string name = toString(kind), out = path("out_" + name);
    const test::CliRun r = run("rectify --rig " + path("rig.yml") + " --left " + path("L.png") + " --right " +
                               path("R.png") + " " + out + " --backend " + name + " --quiet");
    ASSERT_EQ(r.code, 0) << r.out << r.err;
    const cv::Mat l = cv::imread(out + "/frame_000000_left.png", cv::IMREAD_GRAYSCALE);
    const cv::Mat rr = cv::imread(out + "/frame_000000_right.png", cv::IMREAD_GRAYSCALE);
    ASSERT_FALSE(l.empty() || rr.empty()) << r.out;
    double worstRow = 0, worstPlace = 0;
    for (const auto& X : points) {
      const Eigen::Vector2d el = rectifiedPixel(rig_.left, rig_.R1, rig_.P1, projectPixel(left, X));
      const Eigen::Vector2d er = rectifiedPixel(rig_.right, rig_.R2, rig_.P2, projectPixel(right, X));
      for (const Eigen::Vector2d& e : {el, er})
        ASSERT_TRUE(e.x() > 4 && e.y() > 4 && e.x() < kW - 5 && e.y() < kH - 5) << e.transpose();
      const Eigen::Vector2d ml = centroid(l, el), mr = centroid(rr, er);
      worstRow = std::max(worstRow, std::abs(ml.y() - mr.y()));
      worstPlace = std::max({worstPlace, (ml - el).norm(), (mr - er).norm()});
    }
    std::printf(
        "rectify on %s: worst row difference %.3f px (raw %.2f px), worst offset from P1/P2 %.3f px\n",
        name.c_str(), worstRow, rawWorst, worstPlace);
    EXPECT_LT(worstRow, 0.5) << name;
    EXPECT_LT(worstPlace, 0.5) << name;
  }
}

TEST_F(StereoCli, RectifyReadsOneSideBySideStreamLikeTwo) {
  const auto points = scenePoints();
  const cv::Mat l = renderDots(leftView(rig_), points), r = renderDots(rightView(rig_), points);
  cv::Mat sbs, tb;
  cv::hconcat(l, r, sbs);
  cv::vconcat(l, r, tb);
  cv::imwrite(path("L.png"), l);
  cv::imwrite(path("R.png"), r);
  cv::imwrite(path("sbs.png"), sbs);
  cv::imwrite(path("tb.png"), tb);
  const std::string rig = " --rig " + path("rig.yml") + " --quiet --backend cpu";
  ASSERT_EQ(
      run("rectify" + rig + " --left " + path("L.png") + " --right " + path("R.png") + " " + path("two"))
          .code,
      0);
  const test::CliRun s =
      run("rectify" + rig + " " + path("sbs.png") + " " + path("sbs") + " --json --lines 4");
  ASSERT_EQ(s.code, 0) << s.err;
  EXPECT_NE(s.out.find("\"record\":\"summary\""), std::string::npos) << s.out;
  EXPECT_NE(s.out.find("\"pairs\":1"), std::string::npos) << s.out;
  ASSERT_EQ(run("rectify" + rig + " " + path("tb.png") + " " + path("tb") + " --stereo-layout tb").code, 0);
  for (const char* side : {"left", "right"}) {
    const std::string file = std::string("/frame_000000_") + side + ".png";
    const cv::Mat a = cv::imread(path("two") + file), b = cv::imread(path("tb") + file);
    const cv::Mat lined = cv::imread(path("sbs") + file);
    ASSERT_FALSE(a.empty() || b.empty() || lined.empty());
    EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0) << side;
    // --lines draws green rows: the pictures differ there and only there.
    cv::Mat diff;
    cv::absdiff(a, lined, diff);
    cv::Mat rowsChanged;
    cv::reduce(diff.reshape(1, diff.rows), rowsChanged, 1, cv::REDUCE_MAX);
    EXPECT_EQ(cv::countNonZero(rowsChanged), 4) << side;
  }
}

// A folder of side-by-side frames to a video of both rectified views.
TEST_F(StereoCli, RectifyWritesAVideoOfBothViews) {
  std::filesystem::create_directories(path("sbs"));
  for (int f = 0; f < 3; ++f) {
    auto points = scenePoints();
    for (auto& X : points) X.x() += 3.0 * f;
    cv::Mat sbs;
    cv::hconcat(renderDots(leftView(rig_), points), renderDots(rightView(rig_), points), sbs);
    cv::imwrite(path("sbs/" + std::to_string(f) + ".png"), sbs);
  }
  const test::CliRun r = run("rectify --rig " + path("rig.yml") + " " + path("sbs") + " " + path("out.avi") +
                             " --backend cpu --json --quiet --start 1");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("{\"record\":\"pair\",\"frame\":1,"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("{\"record\":\"pair\",\"frame\":2,"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("\"pairs\":2"), std::string::npos) << r.out;
  cv::VideoCapture video(path("out.avi"));
  ASSERT_TRUE(video.isOpened());
  int frames = 0;
  cv::Mat frame;
  while (video.read(frame)) {
    ++frames;
    EXPECT_EQ(frame.cols, 2 * kW);
    EXPECT_EQ(frame.rows, kH);
  }
  EXPECT_EQ(frames, 2);
}

TEST_F(StereoCli, RectifyBadInputIsAOneLineError) {
  cv::imwrite(path("L.png"), cv::Mat(kH, kW, CV_8UC1, cv::Scalar(50)));
  cv::imwrite(path("small.png"), cv::Mat(60, 80, CV_8UC1, cv::Scalar(50)));
  const std::string rig = "rectify --rig " + path("rig.yml") + " --backend cpu --quiet";
  expectBadInput(rig + " --left " + path("L.png") + " --right " + path("small.png") + " out", "same size");
  expectBadInput(rig + " --left " + path("small.png") + " --right " + path("small.png") + " out",
                 "calibrated at 160x120");
  expectBadInput(rig + " --left " + path("L.png") + " out", "--left and --right");
  expectBadInput(rig + " " + path("L.png") + " out --stereo-layout lr", "sbs");
  expectBadInput("rectify --rig " + path("none.yml") + " " + path("L.png") + " out", "no such file");
}

TEST_F(StereoCli, TriangulateRecoversKnownPointsWithResiduals) {
  const auto points = scenePoints();
  const View left = leftView(rig_), right = rightView(rig_);
  {
    std::ofstream csv(path("pts.csv"));
    csv << "id,xl,yl,xr,yr\n";
    for (std::size_t i = 0; i < points.size(); ++i) {
      const Eigen::Vector2d a = projectPixel(left, points[i]), b = projectPixel(right, points[i]);
      char buf[200];
      std::snprintf(buf, sizeof buf, "%zu,%.12f,%.12f,%.12f,%.12f\n", i, a.x(), a.y(), b.x(), b.y());
      csv << buf;
    }
    // A match 2 px off its epipolar line: the residuals must say so.
    const Eigen::Vector2d a = projectPixel(left, points[0]), b = projectPixel(right, points[0]);
    csv << "bad," << a.x() << "," << a.y() << "," << b.x() << "," << b.y() + 2 << "\n";
  }
  const test::CliRun r = run("triangulate --rig " + path("rig.yml") + " --points " + path("pts.csv") +
                             " --out " + path("xyz.csv"));
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  std::fputs(r.out.c_str(), stdout);
  std::string header;
  const auto rows = readCsv(path("xyz.csv"), &header);
  EXPECT_EQ(header, "x_mm,y_mm,z_mm,residual_left_px,residual_right_px,ray_angle_deg");
  ASSERT_EQ(rows.size(), points.size() + 1);
  double worst = 0, worstResidual = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    worst = std::max(worst, (Eigen::Vector3d(rows[i][0], rows[i][1], rows[i][2]) - points[i]).norm());
    worstResidual = std::max({worstResidual, rows[i][3], rows[i][4]});
  }
  std::printf("triangulate: worst 3-D error %.3g mm, worst residual %.3g px\n", worst, worstResidual);
  EXPECT_LT(worst, 1e-3);
  EXPECT_LT(worstResidual, 1e-4);
  // 2 px of vertical disparity shared between the views: about 1 px each.
  const auto& bad = rows.back();
  EXPECT_GT(bad[3], 0.3);
  EXPECT_GT(bad[4], 0.3);
  EXPECT_NEAR(bad[3] + bad[4], 2.0, 0.5);
}

TEST_F(StereoCli, TriangulateBadCsvNamesTheLine) {
  const std::string base =
      "triangulate --rig " + path("rig.yml") + " --out " + path("xyz.csv") + " --points ";
  std::ofstream(path("missing.csv")) << "xl,yl,xr\n1,2,3\n";
  expectBadInput(base + path("missing.csv"), "'yr'");
  std::ofstream(path("nan.csv")) << "xl,yl,xr,yr\n80,60,70,60\n80,nan,70,60\n";
  expectBadInput(base + path("nan.csv"), "nan.csv:3");
  std::ofstream(path("count.csv")) << "xl,yl,xr,yr\n# comment\n80,60,70,60\n\n80,60,70\n";
  expectBadInput(base + path("count.csv"), "count.csv:5");
  std::ofstream(path("text.csv")) << "xl,yl,xr,yr\n80,60,seventy,60\n";
  expectBadInput(base + path("text.csv"), "text.csv:2");
  std::ofstream(path("empty.csv")) << "";
  expectBadInput(base + path("empty.csv"), "empty");
  expectBadInput(base + path("none.csv"), "none.csv");
}

// A rig with over-fitted distortion still triangulates, with a warning.
TEST_F(StereoCli, TriangulateWarnsAboutAnImplausibleRig) {
  std::ofstream(path("pts.csv")) << "xl,yl,xr,yr\n80,60,40,60\n";
  const std::string args = " --points " + path("pts.csv") + " --out " + path("xyz.csv");
  const test::CliRun good = run("triangulate --rig " + path("rig.yml") + args);
  ASSERT_EQ(good.code, 0) << good.err;
  EXPECT_EQ(good.err.find("warning"), std::string::npos) << good.err;
  StereoRig bad = rig_;
  bad.left.distortion = {-3.0, 25.0, 0, 0, -80.0};
  writeRig(path("bad.yml"), bad);
  const test::CliRun r = run("triangulate --rig " + path("bad.yml") + args);
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_NE(
      r.err.find("strand: warning: implausible calibration in " + path("bad.yml") + ": left camera: k2"),
      std::string::npos)
      << r.err;
}

TEST(CalibrationPlausibility, FlagsCraftedBadCoefficientsAndNotAGoodRig) {
  const StereoRig good = smallRig();
  EXPECT_TRUE(implausibleRig(good).empty()) << implausibleRig(good).front();
  const auto has = [](const std::vector<std::string>& w, const std::string& what) {
    for (const auto& s : w)
      if (s.find(what) != std::string::npos) return true;
    return false;
  };
  StereoRig overfit = good;  // huge alternating radial terms
  overfit.left.distortion = {-3.0, 25.0, 0, 0, -80.0};
  const auto w = implausibleRig(overfit);
  EXPECT_TRUE(has(w, "left camera: k2")) << w.size();
  EXPECT_TRUE(has(w, "cancel") || has(w, "folds"));
  EXPECT_FALSE(has(w, "right camera"));
  StereoRig folding = good;  // small terms, but r_d(r) turns back inside the image
  folding.right.distortion = {-1.5, 0, 0, 0, 0};
  EXPECT_TRUE(has(implausibleRig(folding), "right camera: the radial distortion folds"));
  StereoRig offCentre = good;
  offCentre.left.K(0, 2) = 130;
  EXPECT_TRUE(has(implausibleRig(offCentre), "left camera: principal point"));
  StereoRig mismatch = good;
  mismatch.right.K(0, 0) *= 1.3;
  mismatch.right.K(1, 1) *= 1.3;
  EXPECT_TRUE(has(implausibleRig(mismatch), "fx differs between the cameras"));
  StereoRig tangent = good;
  tangent.left.distortion[3] = 0.05;
  EXPECT_TRUE(has(implausibleRig(tangent), "left camera: p2"));
}
