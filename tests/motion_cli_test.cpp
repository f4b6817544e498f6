// `strand motion-segment` end to end: textured frames warped by a known flow
// (probe affine motion plus a needle band moving along its axis), through
// the real Brox flow on the cpu backend, to the mask, axis and tip; and exit
// code 2 with a one-line error for bad input.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <random>
#include <sstream>
#include <vector>

#include "strand/eval/synthetic_motion.hpp"
#include "strand/io/json.hpp"
#include "strand/io/output_folder.hpp"
#include "strand/motion/affine_motion.hpp"
#include "strand/motion/label_mask.hpp"
#include "strand/motion/motion_segmentation.hpp"
#include "strand/optical_flow.hpp"
#include "support/cli_fixture.hpp"
#include "support/test_support.hpp"

using namespace strand;
using namespace strand::motion;
using strand::test::filesIn;
using strand::test::nonEmptyLines;
namespace fs = std::filesystem;

namespace {

using test::CliRun;

// Smooth random texture in [0.1, 0.9]: coarse noise (blobs of a few pixels
// that the flow can track) plus finer speckle, like ultrasound.
cv::Mat texture(int w, int h, std::uint32_t seed) {
  cv::RNG rng(seed);
  cv::Mat coarse(h / 4, w / 4, CV_32F), fine(h, w, CV_32F), out;
  rng.fill(coarse, cv::RNG::UNIFORM, 0.0, 1.0);
  rng.fill(fine, cv::RNG::UNIFORM, 0.0, 1.0);
  cv::resize(coarse, out, cv::Size(w, h), 0, 0, cv::INTER_CUBIC);
  cv::GaussianBlur(fine, fine, cv::Size(0, 0), 1.0);
  out = 0.6 * out + 0.4 * fine;
  cv::normalize(out, out, 0.1, 0.9, cv::NORM_MINMAX);
  return out;
}

cv::Mat to16(const cv::Mat& f) {
  cv::Mat m;
  f.convertTo(m, CV_16U, 65535.0);
  return m;
}

class MotionCli : public test::CliFixture {
 protected:
  MotionCli() : CliFixture("strand_motion_cli_") {}
  void SetUp() override {
    CliFixture::SetUp();
    // Frame 2 = frame 1 moved by the flow: f2(x + w(x)) = f1(x), sampled as
    // f2(x) = f1(x - w(x)) (exact for the constant-flow band, 0.01 px off
    // for the affine part). Made 16 px larger on each side and cropped, so
    // the content that enters the frame at the borders is real texture.
    eval::NeedleFlowScene s;
    s.width = 160;
    s.height = 128;
    s.entry += Eigen::Vector2d(16, 16);
    s.tissue.a = {0.6, 0.008, -0.004, -0.4, 0.003, 0.01};
    s.speed = 2.0;
    const eval::NeedleFlow big = eval::makeNeedleFlow(s);
    // The same motion in the crop's coordinates x' = x - 16.
    tissue_ = s.tissue;
    tissue_.a[0] = s.tissue.at(16, 16).x();
    tissue_.a[3] = s.tissue.at(16, 16).y();
    truth_ = LabelMask(128, 96);
    for (int y = 0; y < 96; ++y)
      for (int x = 0; x < 128; ++x) truth_.set(x, y, big.truth.at(x + 16, y + 16));
    tip_ = big.tip - Eigen::Vector2d(16, 16);
    direction_ = big.direction;
    const cv::Mat full = texture(160, 128, 17);
    cv::Mat mapx(128, 160, CV_32F), mapy(128, 160, CV_32F), moved;
    for (int y = 0; y < 128; ++y)
      for (int x = 0; x < 160; ++x) {
        mapx.at<float>(y, x) = x - big.flow.at(x, y, 0);
        mapy.at<float>(y, x) = y - big.flow.at(x, y, 1);
      }
    cv::remap(full, moved, mapx, mapy, cv::INTER_CUBIC, cv::BORDER_REFLECT);
    const cv::Rect crop(16, 16, 128, 96);
    const cv::Mat f1 = full(crop).clone(), f2 = moved(crop).clone();
    cv::imwrite(path("f1.png"), to16(f1));
    cv::imwrite(path("f2.png"), to16(f2));
    cv::imwrite(path("small.png"), to16(f1(cv::Rect(0, 0, 64, 48))));
    // A short sequence: each frame is the one before moved by the same
    // flow, so every pair has the tissue motion and the band sliding along
    // itself (the band stays where it is; its texture moves).
    fs::create_directories(dir_ / "seq");
    cv::Mat frame = full;
    for (int k = 0; k < kSequenceFrames; ++k) {
      cv::imwrite(path("seq/f" + std::to_string(k) + ".png"), to16(frame(crop)));
      cv::Mat next;
      cv::remap(frame, next, mapx, mapy, cv::INTER_CUBIC, cv::BORDER_REFLECT);
      frame = next;
    }
  }
  static constexpr int kSequenceFrames = 4;
  // The base class's check, for motion-segment's arguments.
  void expectBadInput(const std::string& args, const std::string& mention) const {
    CliFixture::expectBadInput("motion-segment " + args, mention);
  }
  AffineMotion tissue_;
  LabelMask truth_;
  Eigen::Vector2d tip_, direction_;
};

}  // namespace

TEST_F(MotionCli, FindsTheNeedleBandInWarpedFrames) {
  const std::string dir = std::to_string(direction_.x()) + "," + std::to_string(direction_.y());
  const CliRun r = run("motion-segment " + path("f1.png") + " " + path("f2.png") + " --direction " + dir +
                       " " + path("mask.png") + " --backend cpu --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const LabelMask mask = readMaskPicture(path("mask.png"));
  ASSERT_EQ(mask.width(), 128);
  ASSERT_EQ(mask.height(), 96);
  const cv::Mat raw = cv::imread(path("mask.png"), cv::IMREAD_UNCHANGED);
  EXPECT_EQ(raw.type(), CV_8UC1);
  double lo = 0, hi = 0;
  cv::minMaxLoc(raw, &lo, &hi);
  EXPECT_EQ(lo, 0);
  EXPECT_EQ(hi, 255);
  const double iou = intersectionOverUnion(mask, truth_);
  // The JSON: the fitted affine motion, then the axis.
  const io::Json out = io::Json::parse(r.out, nullptr, false);
  ASSERT_FALSE(out.is_discarded()) << r.out;
  ASSERT_TRUE(out.contains("affine") && out.at("affine").contains("a")) << r.out;
  const io::Json& a = out.at("affine").at("a");
  ASSERT_TRUE(a.is_array() && a.size() == 6) << r.out;
  AffineMotion fitted;
  for (std::size_t i = 0; i < fitted.a.size(); ++i) fitted.a[i] = a.at(i).get<double>();
  double affineError = 0;
  for (const auto& [x, y] : {std::pair{0, 0}, std::pair{127, 0}, std::pair{0, 95}, std::pair{127, 95}})
    affineError = std::max(affineError, (fitted.at(x, y) - tissue_.at(x, y)).norm());
  ASSERT_TRUE(out.contains("axis")) << r.out;
  const io::Json& axis = out.at("axis");
  EXPECT_EQ(axis.value("status", io::Json()), "ok") << r.out;
  ASSERT_TRUE(axis.contains("tip")) << r.out;
  ASSERT_TRUE(axis.contains("direction")) << r.out;
  auto pair = [&](const char* key) {
    const io::Json& v = axis.at(key);
    return Eigen::Vector2d(v.at(0).get<double>(), v.at(1).get<double>());
  };
  const double tipError = (pair("tip") - tip_).norm();
  const double axisError =
      std::acos(std::min(1.0, pair("direction").normalized().dot(direction_))) * 180 / 3.14159265;
  std::printf("end to end: IoU %.3f, tip error %.2f px, axis error %.2f deg, affine field error %.3f px\n",
              iou, tipError, axisError, affineError);
  ASSERT_TRUE(out.contains("timings_ms")) << r.out;
  std::printf("\"timings_ms\": %s\n", out.at("timings_ms").dump(2).c_str());
  EXPECT_NEAR(axis.at("area").get<double>(), static_cast<double>(mask.count()), 0.5);
  // Bounds for the whole chain (measured: IoU 0.71, tip 2.1 px, axis 0.2
  // degree, affine 0.05 px; docs/motion-segmentation.md). The flow has soft
  // motion boundaries, so the mask is the band plus about a pixel (IoU ~0.8
  // for the flow itself, SmoothBand in motion_segmentation_test), and the
  // band's front end is an occlusion: the band's texture slides over the
  // tissue ahead of it, the flow there is unreliable over about the 2 px the
  // band moves, and the mask and tip fall short by about that much.
  EXPECT_LT(affineError, 0.15);
  EXPECT_GE(iou, 0.6);
  EXPECT_LT(tipError, 4.0);
  EXPECT_LT(axisError, 2.0);

  // Without --direction: the undirected mode, one summary line.
  const CliRun plain = run("motion-segment " + path("f1.png") + " " + path("f2.png") + " " +
                           path("mask2.png") + " --backend cpu");
  ASSERT_EQ(plain.code, 0) << plain.err;
  EXPECT_EQ(std::count(plain.out.begin(), plain.out.end(), '\n'), 1) << plain.out;
  EXPECT_NE(plain.out.find("tip ("), std::string::npos) << plain.out;
}

TEST_F(MotionCli, BadInputGivesExitCode2AndOneLine) {
  const std::string f1 = path("f1.png"), f2 = path("f2.png"), m = path("m.png");
  expectBadInput(f1 + " " + f2, "expected FRAME1 FRAME2 OUT_MASK.png");
  expectBadInput(f1 + " " + path("small.png") + " " + m + " --backend cpu", "frames differ in size");
  expectBadInput(f1 + " " + path("missing.png") + " " + m, "no such file");
  expectBadInput(f1 + " " + f2 + " " + path("m.jpg"), ".png");
  expectBadInput(f1 + " " + f2 + " " + m + " --direction 0,0", "--direction");
  expectBadInput(f1 + " " + f2 + " " + m + " --direction 1", "--direction");
  expectBadInput(f1 + " " + f2 + " " + m + " --lambda -1", "lambda");
  expectBadInput(f1 + " " + f2 + " " + m + " --k 0", "k");
  expectBadInput(f1 + " " + f2 + " " + m + " --temporal-alpha 2", "--previous");
  expectBadInput(f1 + " " + f2 + " " + m + " --previous " + path("small.png") + " --backend cpu",
                 "previous mask");
  expectBadInput(f1 + " " + f2 + " " + m + " --flow-out f.flo", "--flow-out");
  expectBadInput(f1 + " " + f2 + " " + m + " --scale 1.5", "eta");
}

TEST_F(MotionCli, SegmentsEveryPairOfASequence) {
  const std::string dir = std::to_string(direction_.x()) + "," + std::to_string(direction_.y());
  const CliRun r = run("motion-segment " + path("seq") + " " + path("masks") + " --direction " + dir +
                       " --backend cpu --json --quiet --overlay " + path("ov"));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  const int pairs = kSequenceFrames - 1;
  // One mask and one overlay per pair, named by the pair's first frame.
  EXPECT_EQ(filesIn(dir_ / "masks", "_mask.png"), static_cast<std::size_t>(pairs));
  EXPECT_TRUE(fs::exists(path("masks/frame_000000_mask.png")));
  EXPECT_FALSE(fs::exists(path("masks/frame_000003_mask.png")));
  ASSERT_EQ(filesIn(dir_ / "ov", "_motion.png"), static_cast<std::size_t>(pairs));
  const auto out = nonEmptyLines(r.out);
  ASSERT_EQ(out.size(), static_cast<std::size_t>(pairs + 1)) << r.out;
  for (int k = 0; k < pairs; ++k) {
    const io::Json j = io::Json::parse(out[static_cast<std::size_t>(k)]);
    EXPECT_EQ(j["record"], "pair");
    EXPECT_EQ(j["frame"], k);
    EXPECT_EQ(j["next"], k + 1);
    EXPECT_NEAR(j["timestamp_ms"].get<double>(), k * 1000.0 / 30.0, 1e-6);
    ASSERT_EQ(j["detected"], true) << out[static_cast<std::size_t>(k)];
    EXPECT_EQ(j["status"], "ok");
    const LabelMask mask = readMaskPicture(path("masks/" + io::frameFileName(k, "mask", ".png")));
    EXPECT_EQ(j["area"].get<std::size_t>(), mask.count());
    // The band is where the single-pair test finds it, in every pair (the
    // same bounds as there, a little looser for the frames warped twice or
    // three times).
    EXPECT_GE(intersectionOverUnion(mask, truth_), 0.5) << "pair " << k;
    const Eigen::Vector2d tip(j["tip"][0].get<double>(), j["tip"][1].get<double>());
    EXPECT_LT((tip - tip_).norm(), 6.0) << "pair " << k;
    const Eigen::Vector2d d(j["direction"][0].get<double>(), j["direction"][1].get<double>());
    EXPECT_GT(d.dot(direction_), 0.99) << "pair " << k;
    EXPECT_NEAR(j["angle_deg"].get<double>(), std::atan2(direction_.y(), direction_.x()) * 180 / 3.14159265,
                3.0);
    EXPECT_EQ(j["affine"]["a"].size(), 6u);
    for (const char* stage : {"optical_flow", "affine", "segmentation", "axis"})
      EXPECT_TRUE(j["ms"].contains(stage)) << stage << ": " << out[static_cast<std::size_t>(k)];
  }
  const io::Json s = io::Json::parse(out.back());
  EXPECT_EQ(s["record"], "summary");
  EXPECT_EQ(s["pairs"], pairs);
  EXPECT_EQ(s["detected"], pairs);
  EXPECT_EQ(s["width"], 128);
  EXPECT_EQ(s["height"], 96);
  EXPECT_EQ(s["backend"], "cpu");
  EXPECT_EQ(s["input"], path("seq"));
  EXPECT_EQ(s["flow"]["alpha"], io::jsonFloat(FlowParams{}.alpha));
  EXPECT_EQ(s["flow"]["levels"], FlowParams{}.levels);
  EXPECT_EQ(s["segmentation"]["mode"], "directed");
  EXPECT_EQ(s["segmentation"]["lambda"], MotionSegmentationParams{}.lambda);
  EXPECT_EQ(s["segmentation"]["alpha"], MotionSegmentationParams{}.alpha);
  // The overlay draws on the grey frame: the outline is green.
  const cv::Mat ov = cv::imread(path("ov/frame_000001_motion.png"), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(ov.type(), CV_8UC3);
  EXPECT_EQ(ov.size(), cv::Size(128, 96));
  cv::Mat channels[3];
  cv::split(ov, channels);
  EXPECT_GT(cv::norm(channels[1], channels[2], cv::NORM_INF), 100.0);
}

TEST_F(MotionCli, SequenceOverlayVideoPlaysAtTheSourceRate) {
  // An 8-bit MJPG video of the sequence at 20 fps.
  cv::VideoWriter writer(path("clip.avi"), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 20.0, {128, 96});
  if (!writer.isOpened()) GTEST_SKIP() << "this OpenCV build cannot write an MJPG .avi";
  for (int k = 0; k < kSequenceFrames; ++k) {
    cv::Mat m = cv::imread(path("seq/f" + std::to_string(k) + ".png"), cv::IMREAD_UNCHANGED), m8, bgr;
    m.convertTo(m8, CV_8U, 1.0 / 257);
    cv::cvtColor(m8, bgr, cv::COLOR_GRAY2BGR);
    writer.write(bgr);
  }
  writer.release();
  const CliRun r = run("motion-segment " + path("clip.avi") +
                       " --no-images --backend cpu --quiet --levels 2 " + "--overlay " + path("ov.avi"));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find(std::to_string(kSequenceFrames - 1) + " pairs, 128x96"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(path("masks")));
  cv::VideoCapture cap(path("ov.avi"));
  ASSERT_TRUE(cap.isOpened());
  EXPECT_NEAR(cap.get(cv::CAP_PROP_FPS), 20.0, 1e-6);
  int n = 0;
  for (cv::Mat m; cap.read(m);) ++n;
  EXPECT_EQ(n, kSequenceFrames - 1);
}

TEST_F(MotionCli, SequenceBadInputGivesExitCode2AndOneLine) {
  const std::string seq = path("seq");
  expectBadInput(seq, "INPUT OUTDIR");
  expectBadInput(seq + " " + path("m") + " --frames 1 --backend cpu", "two frames");
  expectBadInput(seq + " " + path("m") + " --flow-out f.tif", "folders");
  expectBadInput(path("f1.png") + " --no-images", "two frames");
  expectBadInput(seq + " " + path("m") + " --previous " + path("small.png") + " --backend cpu",
                 "previous mask");
}
