// `strand flow`, `strand eval-flow` and `strand bench flow` end to end:
// outputs that read back (8-bit, 16-bit and colour frames), a dataset
// evaluation on a small synthetic Sintel-layout folder (no ../shared
// needed), and exit code 2 with a one-line error for each kind of bad input.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>
#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "cpu/cpu_backend.hpp"
#include "strand/eval/flow_eval_synthetic.hpp"
#include "strand/io/convert.hpp"
#include "strand/io/flo_io.hpp"
#include "strand/io/json.hpp"
#include "strand/optical_flow.hpp"
#include "support/cli_fixture.hpp"
#include "support/test_support.hpp"

using namespace strand;
namespace fs = std::filesystem;

namespace {

using test::CliRun;

cv::Mat to8u(const Image& im) {
  cv::Mat m(im.height(), im.width(), CV_8U);
  for (int y = 0; y < im.height(); ++y)
    for (int x = 0; x < im.width(); ++x)
      m.at<std::uint8_t>(y, x) =
          static_cast<std::uint8_t>(std::lround(255.0f * std::clamp(im.at(x, y), 0.0f, 1.0f)));
  return m;
}

class FlowCli : public test::CliFixture {
 protected:
  FlowCli() : CliFixture("strand_flow_cli_") {}
  void SetUp() override {
    CliFixture::SetUp();
    const auto shift = [](double x, double y, double* ox, double* oy) {
      *ox = x + 1.6;
      *oy = y - 0.8;
    };
    pair_ = eval::makeWarpedPair(80, 60, shift, 5);
    cv::imwrite(path("a.png"), to8u(pair_.frame1));
    cv::imwrite(path("b.png"), to8u(pair_.frame2));
  }
  eval::SyntheticFlowPair pair_;
};

}  // namespace

TEST_F(FlowCli, FlowFileAndPictureReadBack) {
  const CliRun r =
      run("flow " + path("a.png") + " " + path("b.png") + " " + path("w.flo") +
          " --backend cpu --visualize " + path("w.png") + " --outer 4 --alpha 0.1 --border mirror");
  ASSERT_EQ(r.code, 0) << r.err;
  const Image flow = io::readFlo(path("w.flo"));
  ASSERT_EQ(flow.width(), 80);
  ASSERT_EQ(flow.height(), 60);
  // The same as the library with the same parameters on the same 8-bit frames.
  FlowParams p;
  p.outerIterations = 4;
  p.alpha = 0.1f;
  p.border = FlowBorder::Mirror;
  auto be = cpu::create();
  const Image a = io::toGrey(cv::imread(path("a.png"), cv::IMREAD_UNCHANGED));
  const Image b = io::toGrey(cv::imread(path("b.png"), cv::IMREAD_UNCHANGED));
  EXPECT_EQ(test::maxAbsDiff(flow, estimateFlow(*be, a, b, p)), 0.0f);
  EXPECT_LT(eval::meanEndpointError(flow, pair_), 0.1);
  const cv::Mat pic = cv::imread(path("w.png"), cv::IMREAD_COLOR);
  ASSERT_FALSE(pic.empty());
  EXPECT_EQ(pic.cols, 80);
}

TEST_F(FlowCli, SixteenBitAndColourFrames) {
  cv::Mat a16, b16, ac, bc;
  cv::imread(path("a.png"), cv::IMREAD_UNCHANGED).convertTo(a16, CV_16U, 257.0);
  cv::imread(path("b.png"), cv::IMREAD_UNCHANGED).convertTo(b16, CV_16U, 257.0);
  cv::imwrite(path("a16.png"), a16);
  cv::imwrite(path("b16.png"), b16);
  cv::cvtColor(cv::imread(path("a.png"), cv::IMREAD_GRAYSCALE), ac, cv::COLOR_GRAY2BGR);
  cv::cvtColor(cv::imread(path("b.png"), cv::IMREAD_GRAYSCALE), bc, cv::COLOR_GRAY2BGR);
  cv::imwrite(path("ac.png"), ac);
  cv::imwrite(path("bc.png"), bc);
  ASSERT_EQ(run("flow " + path("a.png") + " " + path("b.png") + " " + path("g.flo") + " --backend cpu").code,
            0);
  ASSERT_EQ(
      run("flow " + path("a16.png") + " " + path("b16.png") + " " + path("s.flo") + " --backend cpu").code,
      0);
  ASSERT_EQ(
      run("flow " + path("ac.png") + " " + path("bc.png") + " " + path("c.flo") + " --backend cpu").code, 0);
  const Image g = io::readFlo(path("g.flo"));
  // x 257 / 65535 == / 255, and grey -> BGR -> luma is the identity.
  EXPECT_LT(test::maxAbsDiff(g, io::readFlo(path("s.flo"))), 1e-4f);
  EXPECT_LT(test::maxAbsDiff(g, io::readFlo(path("c.flo"))), 1e-4f);
}

TEST_F(FlowCli, BadInputGivesExitCodeTwoAndOneLine) {
  const std::string a = path("a.png"), b = path("b.png"), o = path("o.flo");
  cv::Mat small;
  cv::resize(cv::imread(a, cv::IMREAD_GRAYSCALE), small, cv::Size(40, 30));
  cv::imwrite(path("small.png"), small);
  cv::imwrite(path("tiny.png"), cv::Mat(6, 6, CV_8U, cv::Scalar(100)));
  expectBadInput("flow " + a + " " + path("small.png") + " " + o, "differ in size");
  expectBadInput("flow " + path("missing.png") + " " + b + " " + o, "no such file");
  expectBadInput("flow " + a + " " + b, "expected FRAME1 FRAME2 OUT.flo");
  expectBadInput("flow " + a + " " + b + " " + path("o.tif"), "must be a .flo file");
  expectBadInput("flow " + a + " " + b + " " + o + " --scale 1.2", "eta");
  expectBadInput("flow " + a + " " + b + " " + o + " --scale 0", "eta");
  expectBadInput("flow " + a + " " + b + " " + o + " --alpha -1", "alpha");
  expectBadInput("flow " + a + " " + b + " " + o + " --gamma -2", "gamma");
  expectBadInput("flow " + a + " " + b + " " + o + " --outer 0", "outer iterations");
  expectBadInput("flow " + a + " " + b + " " + o + " --solver 0", "SOR iterations");
  expectBadInput("flow " + a + " " + b + " " + o + " --omega 2.5", "omega");
  expectBadInput("flow " + a + " " + b + " " + o + " --border wrap", "clamp or mirror");
  expectBadInput("flow " + a + " " + b + " " + o + " --levels 40", "cannot build a pyramid");
  expectBadInput("flow " + path("tiny.png") + " " + path("tiny.png") + " " + o, "cannot build a pyramid");
  expectBadInput("flow " + a + " " + b + " " + o + " --alpha x", "expected a number");
  expectBadInput("eval-flow", "--dataset DIR is required");
  expectBadInput("eval-flow --dataset " + path("nowhere"), "does not exist");
  fs::create_directories(path("empty"));
  expectBadInput("eval-flow --dataset " + path("empty"), "no evaluation pairs found");
  // A corrupt ground-truth file in an otherwise complete dataset.
  const fs::path seq = dir_ / "bad" / "sintel" / "seq";
  fs::create_directories(seq / "gt");
  fs::copy_file(a, seq / "frame_0002.png");
  fs::copy_file(b, seq / "frame_0003.png");
  std::ofstream(seq / "gt" / "frame_0002.flo") << "PIEH";
  expectBadInput("eval-flow --dataset " + path("bad"), "frame_0002.flo");
}

TEST_F(FlowCli, EvalFlowOnASintelLayoutFolder) {
  const fs::path seq = dir_ / "data" / "sintel" / "synthetic";
  fs::create_directories(seq / "gt" / "invalid");
  fs::create_directories(seq / "gt" / "occlusions");
  fs::copy_file(path("a.png"), seq / "frame_0002.png");
  fs::copy_file(path("b.png"), seq / "frame_0003.png");
  io::writeFlo((seq / "gt" / "frame_0002.flo").string(), pair_.truth);
  cv::Mat invalid(60, 80, CV_8U), occ(60, 80, CV_8U, cv::Scalar(0));
  for (int y = 0; y < 60; ++y)
    for (int x = 0; x < 80; ++x) invalid.at<std::uint8_t>(y, x) = pair_.valid[y * 80 + x] ? 0 : 255;
  occ(cv::Rect(30, 20, 10, 10)).setTo(255);
  cv::imwrite((seq / "gt" / "invalid" / "frame_0002.png").string(), invalid);
  cv::imwrite((seq / "gt" / "occlusions" / "frame_0002.png").string(), occ);
  const CliRun r = run("eval-flow --dataset " + path("data") + " --backend cpu --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const io::Json report = io::Json::parse(r.out, nullptr, false);
  ASSERT_FALSE(report.is_discarded()) << r.out;
  const io::Json& pairs = report.at("pairs");
  const auto sintel = std::find_if(pairs.begin(), pairs.end(), [](const io::Json& p) {
    return p.value("pair", io::Json()) == "sintel synthetic";
  });
  ASSERT_NE(sintel, pairs.end()) << r.out;
  EXPECT_TRUE(sintel->at("errors").contains("noc")) << r.out;
  // The table: the yosemite folder is reported as skipped.
  const CliRun t = run("eval-flow --dataset " + path("data") + " --backend cpu");
  ASSERT_EQ(t.code, 0) << t.err;
  EXPECT_NE(t.out.find("| sintel synthetic | 80x60 | all |"), std::string::npos) << t.out;
  EXPECT_NE(t.out.find("skipped"), std::string::npos) << t.out;
}

TEST_F(FlowCli, BenchFlowPrintsTheStageFields) {
  const CliRun r = run("bench flow --backend cpu --size 64x48 --frames 2 --warmup 0 --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const io::Json bench = io::Json::parse(r.out, nullptr, false);
  ASSERT_FALSE(bench.is_discarded()) << r.out;
  EXPECT_EQ(bench.value("stage", io::Json()), "flow") << r.out;
  EXPECT_EQ(bench.value("backend", io::Json()), "cpu") << r.out;
  EXPECT_EQ(bench.value("width", io::Json()), 64) << r.out;
  EXPECT_EQ(bench.value("timing", io::Json()), "device") << r.out;
  for (const char* field : {"median_ms", "p90_ms", "mpix_per_s"}) {
    EXPECT_TRUE(bench.contains(field)) << field << " in " << r.out;
  }
}
