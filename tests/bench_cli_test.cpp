// `strand bench` on the user's frames and end to end: a PNG folder and a
// video written under the build tree (128x96, a few frames), the JSON record
// of `bench STAGE --input` (frame size, frame counts, the parameters), the
// end-to-end and device figures of `bench pipeline`, the parameters in the
// synthetic records, and one-line errors for bad inputs. No timings are
// asserted beyond sanity relations (fps > 0, latency >= device time).
#include <gtest/gtest.h>

#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <string>

#include "strand/io/json.hpp"
#include "support/cli_fixture.hpp"

using namespace strand;
namespace fs = std::filesystem;

namespace {

constexpr int kWidth = 128, kHeight = 96;

// Frame k: a bright line on a dark background, moved 2 px right per frame.
cv::Mat movingLine(int k) {
  cv::Mat m(kHeight, kWidth, CV_8UC3, cv::Scalar::all(30));
  cv::line(m, {20 + 2 * k, 0}, {60 + 2 * k, kHeight - 1}, cv::Scalar::all(220), 3);
  cv::GaussianBlur(m, m, {5, 5}, 1.0);
  return m;
}

class BenchCli : public test::CliFixture {
 protected:
  BenchCli() : CliFixture("strand_bench_cli_") {}
  void SetUp() override {
    CliFixture::SetUp();
    // The generated inputs live in the build tree, not in /tmp.
    fs::remove_all(dir_);
    dir_ = fs::path(STRAND_TEST_TMP_DIR) / ::testing::UnitTest::GetInstance()->current_test_info()->name();
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "seq");
    for (int k = 0; k < kSeqFrames; ++k)
      cv::imwrite(path("seq/f" + std::to_string(k) + ".png"), movingLine(k));
    cv::VideoWriter writer(path("clip.avi"), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 25.0,
                           {kWidth, kHeight});
    if (writer.isOpened()) {
      for (int k = 0; k < kVideoFrames; ++k) writer.write(movingLine(k));
      writer.release();
      video_ = path("clip.avi");
    }
  }
  // One JSON line on stdout, exit 0.
  io::Json runJson(const std::string& args) {
    const test::CliRun r = run(args);
    EXPECT_EQ(r.code, 0) << args << "\n" << r.err;
    if (r.code != 0) return io::Json::object();
    return io::Json::parse(r.out);
  }
  static constexpr int kSeqFrames = 3, kVideoFrames = 8;
  std::string video_;  // empty when this OpenCV cannot write MJPG .avi
};

#define REQUIRE_VIDEO() \
  if (video_.empty())   \
  GTEST_SKIP() << "this OpenCV build cannot write an MJPG .avi, so there is no video to read"

TEST_F(BenchCli, FrangiOnAPngFolderRecordsSizeFramesAndParameters) {
  const io::Json j = runJson("bench frangi --input " + path("seq") +
                             " --backend cpu --frames 5 --warmup 1 --sigmas 1.5,3 "
                             "--dark --c auto --json");
  ASSERT_TRUE(j.is_object());
  EXPECT_EQ(j.at("stage"), "frangi");
  EXPECT_EQ(j.at("width"), kWidth);
  EXPECT_EQ(j.at("height"), kHeight);
  EXPECT_EQ(j.at("frames"), 5);  // timed frames, cycling through the folder
  EXPECT_EQ(j.at("input"), path("seq"));
  EXPECT_EQ(j.at("input_kind"), "image sequence");
  EXPECT_EQ(j.at("input_frames"), kSeqFrames);
  EXPECT_EQ(j.at("backend"), "cpu");
  EXPECT_FALSE(j.at("device").get<std::string>().empty());
  EXPECT_EQ(j.at("timing"), "device");
  EXPECT_GT(j.at("median_ms").get<double>(), 0.0);
  const io::Json& p = j.at("params").at("frangi");
  EXPECT_EQ(p.at("sigmas"), io::Json::parse("[1.5, 3]"));
  EXPECT_EQ(p.at("polarity"), "dark");
  EXPECT_EQ(p.at("c"), "auto");
  EXPECT_FALSE(j.at("params").contains("directional_blur"));  // frangi runs alone
}

TEST_F(BenchCli, FrangiOnAVideoReadsOnlyTheFramesItTimes) {
  REQUIRE_VIDEO();
  const io::Json j =
      runJson("bench frangi --input " + video_ + " --backend cpu --frames 2 --warmup 1 --json");
  ASSERT_TRUE(j.is_object());
  EXPECT_EQ(j.at("frames"), 2);
  EXPECT_EQ(j.at("warmup"), 1);
  EXPECT_EQ(j.at("input_kind"), "video");
  EXPECT_EQ(j.at("input_frames"), 3);  // of 8: one warm-up and two timed frames
  EXPECT_EQ(j.at("params").at("frangi").at("sigmas"), io::Json::parse("[2]"));
}

TEST_F(BenchCli, FlowOnAVideoTakesConsecutivePairs) {
  REQUIRE_VIDEO();
  const io::Json j = runJson("bench flow --input " + video_ +
                             " --backend cpu --frames 2 --warmup 0 --alpha 0.1 --outer 2 --json");
  ASSERT_TRUE(j.is_object());
  EXPECT_EQ(j.at("width"), kWidth);
  EXPECT_EQ(j.at("height"), kHeight);
  EXPECT_EQ(j.at("frames"), 2);
  EXPECT_EQ(j.at("input_kind"), "video");
  EXPECT_EQ(j.at("input_frames"), 3);  // two pairs: frames 0-1 and 1-2
  EXPECT_EQ(j.at("params").at("optical_flow").at("outer"), 2);
  EXPECT_DOUBLE_EQ(j.at("params").at("optical_flow").at("alpha").get<double>(), 0.1);
}

TEST_F(BenchCli, SyntheticRecordsCarryTheParametersToo) {
  const io::Json j = runJson(
      "bench segment --backend cpu --size 64x48 --frames 2 --warmup 0 --blur 2 "
      "--blur-mode tensor --in-flight 2 --json");
  ASSERT_TRUE(j.is_object());
  EXPECT_EQ(j.at("input"), "synthetic");
  EXPECT_EQ(j.at("width"), 64);
  EXPECT_EQ(j.at("frames_in_flight"), 2);
  EXPECT_EQ(j.at("params").at("frangi").at("sigmas"), io::Json::parse("[2]"));
  EXPECT_EQ(j.at("params").at("directional_blur").at("sigma"), 2);
  EXPECT_EQ(j.at("params").at("directional_blur").at("mode"), "tensor");
}

TEST_F(BenchCli, PipelineOnAVideoReportsEndToEndAndDeviceFigures) {
  REQUIRE_VIDEO();
  const io::Json j =
      runJson("bench pipeline --input " + video_ + " --backend cpu --frames 20 --warmup 2 --blur 1 --json");
  ASSERT_TRUE(j.is_object());
  EXPECT_EQ(j.at("record"), "pipeline");
  EXPECT_EQ(j.at("stage"), "segment");
  EXPECT_EQ(j.at("stages"), io::Json::parse(R"(["frangi", "directional_blur"])"));
  EXPECT_EQ(j.at("width"), kWidth);
  EXPECT_EQ(j.at("height"), kHeight);
  EXPECT_EQ(j.at("frames"), kVideoFrames - 2);  // the video ends before --frames
  EXPECT_EQ(j.at("frames_in_flight"), 2);
  EXPECT_GT(j.at("fps").get<double>(), 0.0);
  const double device = j.at("device_median_ms").get<double>();
  EXPECT_GT(device, 0.0);
  EXPECT_GT(j.at("device_fps").get<double>(), 0.0);
  // A frame's end-to-end latency holds its device time.
  EXPECT_GE(j.at("latency_median_ms").get<double>(), device);
  EXPECT_GE(j.at("latency_p90_ms").get<double>(), j.at("latency_median_ms").get<double>());
  EXPECT_GT(j.at("decode_median_ms").get<double>(), 0.0);
  EXPECT_GT(j.at("stage_median_ms").at("frangi").get<double>(), 0.0);
  EXPECT_GT(j.at("stage_median_ms").at("directional_blur").get<double>(), 0.0);
  EXPECT_EQ(j.at("params").at("directional_blur").at("sigma"), 1);
  EXPECT_EQ(j.at("backend"), "cpu");
}

TEST_F(BenchCli, PipelineWithOneFrameInFlightAndTheFrangiStageAlone) {
  REQUIRE_VIDEO();
  const io::Json j = runJson("bench pipeline --input " + video_ +
                             " --stage frangi --in-flight 1 --backend cpu --frames 3 --warmup 1 "
                             "--json");
  ASSERT_TRUE(j.is_object());
  EXPECT_EQ(j.at("stages"), io::Json::parse(R"(["frangi"])"));
  EXPECT_EQ(j.at("frames"), 3);
  EXPECT_EQ(j.at("frames_in_flight"), 1);
  // One frame at a time: the run's wall time holds the frames' device times,
  // and two of the three are at least the median.
  EXPECT_GE(j.at("seconds").get<double>() * 1000.0, 2 * j.at("device_median_ms").get<double>());
}

TEST_F(BenchCli, BadInputsAreOneLineExitTwo) {
  expectBadInput("bench frangi --input " + path("missing.avi") + " --backend cpu", "missing.avi");
  expectBadInput("bench frangi --input '" + path("seq/*.jpg") + "' --backend cpu", "seq/*.jpg");
  expectBadInput("bench remap --input " + path("seq") + " --backend cpu", "remap");
  expectBadInput("bench project --input " + path("seq") + " --backend cpu", "project");
  expectBadInput("bench flow --input " + path("seq/f0.png") + " --backend cpu", "pairs");
  expectBadInput("bench frangi --input " + path("seq") + " --size 64x48 --backend cpu", "--size");
  expectBadInput("bench pipeline --backend cpu", "--input");
  expectBadInput("bench pipeline --input " + path("missing.avi") + " --backend cpu", "missing.avi");
  expectBadInput("bench pipeline --input " + path("seq") + " --stage reproject --backend cpu", "reproject");
  expectBadInput("bench pipeline --input " + path("seq") + " --warmup 3 --backend cpu", "--warmup 3");
  expectBadInput("bench frangi --stage segment --backend cpu", "--stage");
}

}  // namespace
