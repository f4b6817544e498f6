// `strand frangi` and `strand flow` on sequences end to end: a folder and a
// video in, per-frame files, overlays (a PNG folder and an .avi), JSON Lines,
// progress lines, the near-zero V warning, --version, and one-line errors.
// Inputs are tiny (64x48, 3-4 frames) and written by the test.
#include <gtest/gtest.h>

#include <unistd.h>
#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <sstream>
#include <vector>

#include "strand/io/float_tiff.hpp"
#include "strand/io/json.hpp"
#include "support/cli_fixture.hpp"
#include "support/test_support.hpp"

using namespace strand;
using strand::test::filesIn;
using strand::test::nonEmptyLines;
namespace fs = std::filesystem;

namespace {

using test::CliRun;

// Frame k: a bright line on a dark background, moved 2 px right per frame.
cv::Mat movingLine(int k) {
  cv::Mat m(48, 64, CV_8UC3, cv::Scalar::all(30));
  cv::line(m, {10 + 2 * k, 0}, {30 + 2 * k, 47}, cv::Scalar::all(220), 3);
  cv::GaussianBlur(m, m, {5, 5}, 1.0);
  return m;
}

int videoFrames(const std::string& path) {
  cv::VideoCapture cap(path);
  int n = 0;
  for (cv::Mat m; cap.read(m);) ++n;
  return n;
}

class VideoCommands : public test::CliFixture {
 protected:
  VideoCommands() : CliFixture("strand_video_cli_") {}
  void SetUp() override {
    CliFixture::SetUp();
    fs::create_directories(dir_ / "seq");
    for (int k = 0; k < 4; ++k) cv::imwrite(path("seq/f" + std::to_string(k) + ".png"), movingLine(k));
    cv::VideoWriter writer(path("clip.avi"), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 25.0, {64, 48});
    if (writer.isOpened()) {
      for (int k = 0; k < 4; ++k) writer.write(movingLine(k));
      writer.release();
      video_ = path("clip.avi");
    }
  }
  std::string video_;  // empty when this OpenCV cannot write MJPG .avi
};

#define REQUIRE_VIDEO() \
  if (video_.empty())   \
  GTEST_SKIP() << "this OpenCV build cannot write an MJPG .avi, so there is no video to read"

}  // namespace

TEST_F(VideoCommands, VersionPrintsTheProjectVersion) {
  const CliRun r = run("--version");
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out, std::string("strand ") + STRAND_TEST_VERSION + "\n");
}

TEST_F(VideoCommands, FrangiFolderWritesOneTiffPerFrame) {
  const CliRun r = run("frangi " + path("seq") + " " + path("out") + " --backend cpu --direction " +
                       path("out") + " --scale-out " + path("scales") + " --quiet --c 0.2");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(filesIn(dir_ / "out", "_vesselness.tif"), 4u);
  EXPECT_EQ(filesIn(dir_ / "out", "_direction.tif"), 4u);
  EXPECT_EQ(filesIn(dir_ / "scales", "_scale.tif"), 4u);
  const Image v = io::readFloatTiffFile(path("out/frame_000003_vesselness.tif"));
  EXPECT_EQ(v.width(), 64);
  EXPECT_EQ(v.height(), 48);
  EXPECT_EQ(io::readFloatTiffFile(path("out/frame_000000_direction.tif")).channels(), 2);
  EXPECT_NE(r.out.find("4 frames, 64x48"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("V: min "), std::string::npos) << r.out;
  EXPECT_EQ(r.err, "");
}

TEST_F(VideoCommands, FrangiVideoWithRange) {
  REQUIRE_VIDEO();
  const CliRun r = run("frangi " + video_ + " " + path("out") + " --backend cpu --start 1 --step 2 --quiet");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(filesIn(dir_ / "out", ".tif"), 2u);
  EXPECT_TRUE(fs::exists(path("out/frame_000001_vesselness.tif")));
  EXPECT_TRUE(fs::exists(path("out/frame_000003_vesselness.tif")));
}

TEST_F(VideoCommands, FrangiNoImagesWritesNothing) {
  const CliRun r = run("frangi " + path("seq") + " --no-images --backend cpu --quiet");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(filesIn(dir_, ".tif"), 0u);
  EXPECT_FALSE(fs::exists(path("out")));
  EXPECT_NE(r.out.find("4 frames"), std::string::npos) << r.out;
}

TEST_F(VideoCommands, FrangiOverlayToAFolderOfPngs) {
  const CliRun r =
      run("frangi " + path("seq") + " --no-images --backend cpu --quiet --overlay " + path("ov"));
  ASSERT_EQ(r.code, 0) << r.err;
  ASSERT_EQ(filesIn(dir_ / "ov", "_overlay.png"), 4u);
  const cv::Mat m = cv::imread(path("ov/frame_000002_overlay.png"), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(m.type(), CV_8UC3);
  EXPECT_EQ(m.size(), cv::Size(64, 48));
  // The ridge is drawn in colour; the grey frame alone has none.
  cv::Mat channels[3];
  cv::split(m, channels);
  EXPECT_GT(cv::norm(channels[0], channels[2], cv::NORM_INF), 30.0);
}

TEST_F(VideoCommands, FrangiOverlayToAnAvi) {
  REQUIRE_VIDEO();
  const CliRun r = run("frangi " + video_ + " --no-images --backend cpu --quiet --overlay " + path("ov.avi"));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(videoFrames(path("ov.avi")), 4);
}

TEST_F(VideoCommands, FrangiSingleImageOverlayPng) {
  const CliRun r = run("frangi " + path("seq/f0.png") + " " + path("v.tif") + " --backend cpu --overlay " +
                       path("ov.png"));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(cv::imread(path("ov.png")).size(), cv::Size(64, 48));
  const auto out = nonEmptyLines(r.out);
  ASSERT_EQ(out.size(), 2u) << r.out;
  EXPECT_EQ(out[1].rfind("V: min ", 0), 0u) << out[1];
}

TEST_F(VideoCommands, FrangiJsonLinesOnePerFramePlusSummary) {
  const CliRun r = run("frangi " + path("seq") + " --no-images --backend cpu --json --quiet --sigma 1.5");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto out = nonEmptyLines(r.out);
  ASSERT_EQ(out.size(), 5u) << r.out;
  for (int k = 0; k < 4; ++k) {
    const io::Json j = io::Json::parse(out[static_cast<std::size_t>(k)]);
    EXPECT_EQ(j["record"], "frame");
    EXPECT_EQ(j["frame"], k);
    EXPECT_NEAR(j["timestamp_ms"].get<double>(), k * 1000.0 / 30.0, 1e-6);
    EXPECT_LE(j["v"]["min"].get<double>(), j["v"]["p50"].get<double>());
    EXPECT_LE(j["v"]["p99"].get<double>(), j["v"]["max"].get<double>());
    EXPECT_GT(j["v"]["max"].get<double>(), 0.0);
    EXPECT_TRUE(j["ms"].contains("frangi")) << out[static_cast<std::size_t>(k)];
  }
  const io::Json s = io::Json::parse(out[4]);
  EXPECT_EQ(s["record"], "summary");
  EXPECT_EQ(s["frames"], 4);
  EXPECT_EQ(s["sigmas"], io::Json::array({1.5}));
  EXPECT_EQ(s["beta"], 0.5);
  EXPECT_EQ(s["c"], "auto");  // strand frangi's default
  EXPECT_EQ(s["polarity"], "bright");
  EXPECT_TRUE(s["blur"].is_null());
  EXPECT_EQ(s["backend"], "cpu");
  EXPECT_EQ(s["input"], path("seq"));
}

TEST_F(VideoCommands, FrangiSingleImageJsonIsOneObject) {
  const CliRun r =
      run("frangi " + path("seq/f0.png") + " " + path("v.tif") + " --backend cpu --json --blur 1");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto out = nonEmptyLines(r.out);
  ASSERT_EQ(out.size(), 1u) << r.out;
  const io::Json j = io::Json::parse(out[0]);
  EXPECT_EQ(j["width"], 64);
  EXPECT_EQ(j["blur"]["sigma"], 1.0);
  EXPECT_GT(j["v"]["max"].get<double>(), 0.0);
}

TEST_F(VideoCommands, ProgressPlainLinesWhenNotATerminal) {
  const CliRun r = run("frangi " + path("seq") + " --no-images --backend cpu --c 0.2");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto err = nonEmptyLines(r.err);
  ASSERT_FALSE(err.empty());
  // Not a terminal: whole lines, no carriage returns; the last one is the last frame.
  EXPECT_EQ(r.err.find('\r'), std::string::npos);
  EXPECT_EQ(err.back().rfind("frangi: frame 4/4", 0), 0u) << r.err;
  EXPECT_EQ(run("frangi " + path("seq") + " --no-images --backend cpu --quiet --c 0.2").err, "");
}

TEST_F(VideoCommands, NearZeroVesselnessWarnsToTryCAuto) {
  // A faint line: its Hessian is far below what --c 15 expects.
  cv::Mat faint(48, 64, CV_8U, cv::Scalar(100));
  cv::line(faint, {10, 0}, {30, 47}, cv::Scalar(101), 3);
  cv::imwrite(path("faint.png"), faint);
  const CliRun r = run("frangi " + path("faint.png") + " " + path("v.tif") + " --backend cpu --c 15");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("warning: max V is"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("--c auto"), std::string::npos) << r.err;
  const CliRun a = run("frangi " + path("faint.png") + " " + path("v.tif") + " --backend cpu --c auto");
  ASSERT_EQ(a.code, 0) << a.err;
  EXPECT_EQ(a.err, "");
  // A clear line with a c that suits it: no warning.
  const CliRun bright = run("frangi " + path("seq/f0.png") + " " + path("v.tif") + " --backend cpu --c 0.2");
  EXPECT_EQ(bright.err, "");
}

TEST_F(VideoCommands, FlowSequenceOneFloPerPair) {
  const CliRun r = run("flow " + path("seq") + " " + path("flows") + " --backend cpu --quiet --overlay " +
                       path("wheel") + " --levels 2");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(filesIn(dir_ / "flows", "_flow.flo"), 3u);
  EXPECT_TRUE(fs::exists(path("flows/frame_000000_flow.flo")));
  EXPECT_FALSE(fs::exists(path("flows/frame_000003_flow.flo")));
  EXPECT_EQ(filesIn(dir_ / "wheel", "_flow.png"), 3u);
  EXPECT_NE(r.out.find("3 pairs"), std::string::npos) << r.out;
}

TEST_F(VideoCommands, FlowVideoJsonLines) {
  REQUIRE_VIDEO();
  const CliRun r = run("flow " + video_ + " --no-images --backend cpu --json --quiet --frames 3 --levels 2 " +
                       "--overlay " + path("wheel.avi"));
  ASSERT_EQ(r.code, 0) << r.err;
  const auto out = nonEmptyLines(r.out);
  ASSERT_EQ(out.size(), 3u) << r.out;  // 2 pairs + the summary
  for (int k = 0; k < 2; ++k) {
    const io::Json j = io::Json::parse(out[static_cast<std::size_t>(k)]);
    EXPECT_EQ(j["record"], "pair");
    EXPECT_EQ(j["frame"], k);
    EXPECT_EQ(j["next"], k + 1);
    // The line moves 2 px right per frame.
    EXPECT_GT(j["max_px"].get<double>(), 0.5);
    EXPECT_GE(j["max_px"].get<double>(), j["mean_px"].get<double>());
  }
  const io::Json s = io::Json::parse(out[2]);
  EXPECT_EQ(s["record"], "summary");
  EXPECT_EQ(s["pairs"], 2);
  EXPECT_EQ(s["levels"], 2);
  EXPECT_EQ(videoFrames(path("wheel.avi")), 2);
}

TEST_F(VideoCommands, BadSequenceInputIsOneLineExitTwo) {
  expectBadInput("frangi " + path("nowhere/*.png") + " " + path("out"), "nowhere");
  fs::create_directories(dir_ / "empty");
  expectBadInput("frangi " + path("empty") + " " + path("out"), "empty");
  expectBadInput("frangi " + path("seq") + " " + path("out") + " --start 9", "range");
  expectBadInput("frangi " + path("seq") + " " + path("out") + " --step 0", "step");
  expectBadInput("frangi " + path("seq/f0.png") + " " + path("v.tif") + " --start 2", "--start");
  expectBadInput("frangi " + path("seq") + " " + path("out") + " --overlay " + path("no/such/dir/o.avi"),
                 "no such folder");
  expectBadInput("frangi " + path("seq") + " " + path("out.tif"), "folders");
  expectBadInput("frangi camera:x " + path("out"), "camera");
  expectBadInput("flow " + path("seq/f0.png") + " " + path("flows"), "two frames");
  expectBadInput("flow " + path("seq") + " " + path("flows") + " --frames 1", "two frames");
  expectBadInput("flow " + path("seq") + " " + path("flows") + " --visualize " + path("w.png"), "--overlay");
}

TEST_F(VideoCommands, FrangiCDefaultsToAuto) {
  // Without --c, c = max(S)/2 per scale: the line's V reaches the upper part
  // of [0, 1]. With the stage's own default, --c 15, the same line gives V
  // far below 1e-3 and the warning.
  const std::string in = path("seq/f0.png");
  const CliRun byDefault = run("frangi " + in + " " + path("a.tif") + " --backend cpu --json");
  const CliRun fixed = run("frangi " + in + " " + path("f.tif") + " --backend cpu --json --c 15");
  const CliRun automatic = run("frangi " + in + " " + path("b.tif") + " --backend cpu --json --c auto");
  ASSERT_EQ(byDefault.code, 0) << byDefault.err;
  ASSERT_EQ(fixed.code, 0) << fixed.err;
  ASSERT_EQ(automatic.code, 0) << automatic.err;
  const io::Json d = io::Json::parse(byDefault.out), f = io::Json::parse(fixed.out);
  EXPECT_EQ(d["c"], "auto");
  EXPECT_EQ(f["c"], 15.0);
  EXPECT_GT(d["v"]["max"].get<double>(), 0.3) << byDefault.out;
  EXPECT_LT(f["v"]["max"].get<double>(), 1e-3) << fixed.out;
  EXPECT_EQ(byDefault.err, "");
  EXPECT_NE(fixed.err.find("warning: max V is"), std::string::npos) << fixed.err;
  // The default is --c auto itself, to the bit.
  EXPECT_EQ(test::maxAbsDiff(io::readFloatTiffFile(path("a.tif")), io::readFloatTiffFile(path("b.tif"))),
            0.0f);
  // --help says so.
  const CliRun help = run("frangi --help");
  EXPECT_NE(help.out.find("--c C|auto=auto"), std::string::npos) << help.out;
}

TEST_F(VideoCommands, FrangiDirectionComponentsReadBackWithCvImread) {
  const CliRun r =
      run("frangi " + path("seq/f1.png") + " " + path("v.tif") + " --backend cpu --direction " +
          path("d.tif") + " --direction-x " + path("dx.tif") + " --direction-y " + path("dy.tif"));
  ASSERT_EQ(r.code, 0) << r.err;
  const Image d = io::readFloatTiffFile(path("d.tif"));
  ASSERT_EQ(d.channels(), 2);
  for (int c = 0; c < 2; ++c) {
    const cv::Mat m = cv::imread(path(c == 0 ? "dx.tif" : "dy.tif"), cv::IMREAD_UNCHANGED);
    ASSERT_FALSE(m.empty()) << "cv::imread cannot read component " << c;
    ASSERT_EQ(m.type(), CV_32FC1);
    ASSERT_EQ(m.size(), cv::Size(64, 48));
    double worst = 0, largest = 0;
    for (int y = 0; y < 48; ++y)
      for (int x = 0; x < 64; ++x) {
        worst = std::max(worst, static_cast<double>(std::abs(m.at<float>(y, x) - d.at(x, y, c))));
        largest = std::max(largest, static_cast<double>(std::abs(d.at(x, y, c))));
      }
    EXPECT_EQ(worst, 0.0) << "component " << c;
    EXPECT_GT(largest, 0.1) << "component " << c << " is not all zero";
  }
  // A sequence: folders of frame_NNNNNN_direction_x.tif and _y.tif.
  const CliRun q = run("frangi " + path("seq") + " " + path("out") + " --backend cpu --quiet --direction-x " +
                       path("dirs") + " --direction-y " + path("dirs"));
  ASSERT_EQ(q.code, 0) << q.err;
  EXPECT_EQ(filesIn(dir_ / "dirs", "_direction_x.tif"), 4u);
  EXPECT_EQ(filesIn(dir_ / "dirs", "_direction_y.tif"), 4u);
  EXPECT_EQ(cv::imread(path("dirs/frame_000002_direction_y.tif"), cv::IMREAD_UNCHANGED).type(), CV_32FC1);
  expectBadInput("frangi " + path("seq/f1.png") + " " + path("v.tif") + " --direction-x " + path("dx.tif"),
                 "--direction-y");
  expectBadInput("frangi " + path("seq/f1.png") + " " + path("v.tif") + " --direction-x " + path("dx.png") +
                     " --direction-y " + path("dy.tif"),
                 ".tif");
}

namespace {

double videoFps(const std::string& path) {
  cv::VideoCapture cap(path);
  return cap.isOpened() ? cap.get(cv::CAP_PROP_FPS) : -1;
}

}  // namespace

TEST_F(VideoCommands, OverlayVideoFollowsTheSourceFps) {
  REQUIRE_VIDEO();
  ASSERT_NEAR(videoFps(video_), 25.0, 1e-6);
  const std::string frangi = "frangi " + video_ + " --no-images --backend cpu --quiet --overlay ";
  ASSERT_EQ(run(frangi + path("a.avi")).code, 0);
  EXPECT_NEAR(videoFps(path("a.avi")), 25.0, 1e-6);
  // --fps is the overlay's rate when given.
  ASSERT_EQ(run(frangi + path("b.avi") + " --fps 10").code, 0);
  EXPECT_NEAR(videoFps(path("b.avi")), 10.0, 1e-6);
  // Every second frame: half the rate, so the overlay lasts as long as the source.
  ASSERT_EQ(run(frangi + path("c.avi") + " --step 2").code, 0);
  EXPECT_NEAR(videoFps(path("c.avi")), 12.5, 1e-6);
  EXPECT_EQ(videoFrames(path("c.avi")), 2);
  const CliRun flow =
      run("flow " + video_ + " --no-images --backend cpu --quiet --levels 2 --overlay " + path("w.avi"));
  ASSERT_EQ(flow.code, 0) << flow.err;
  EXPECT_NEAR(videoFps(path("w.avi")), 25.0, 1e-6);
  // Image sequences have no rate of their own: --fps, else 30.
  ASSERT_EQ(
      run("frangi " + path("seq") + " --no-images --backend cpu --quiet --overlay " + path("s.avi")).code, 0);
  EXPECT_NEAR(videoFps(path("s.avi")), 30.0, 1e-6);
}
