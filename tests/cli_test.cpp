// The command line end to end: outputs that read back, and exit code 2 with
// a one-line error for each kind of bad input.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "cpu/cpu_backend.hpp"
#include "strand/eval/synthetic_scene.hpp"
#include "strand/io/convert.hpp"
#include "strand/io/float_tiff.hpp"
#include "strand/io/json.hpp"
#include "strand/segmentation.hpp"
#include "strand/stage_registry.hpp"
#include "support/cli_fixture.hpp"
#include "support/test_support.hpp"

using namespace strand;
namespace fs = std::filesystem;

namespace {

using test::CliRun;

class Cli : public test::CliFixture {
 protected:
  Cli() : CliFixture("strand_cli_") {}
  void SetUp() override {
    CliFixture::SetUp();
    scene_ = eval::makeSutureScene(128, 96, 3);
    cv::imwrite(path("scene.png"), scene_);
  }
  cv::Mat scene_;
};

}  // namespace

TEST_F(Cli, FrangiOutputsReadBack) {
  const CliRun r =
      run("frangi " + path("scene.png") + " " + path("v.tif") + " --backend cpu --sigmas 1.5,2.5 --dark" +
          " --direction " + path("d.tif") + " --scale-out " + path("s.tif"));
  ASSERT_EQ(r.code, 0) << r.err;
  // V is a 1-channel float TIFF that OpenCV reads.
  cv::Mat v = cv::imread(path("v.tif"), cv::IMREAD_UNCHANGED);
  ASSERT_FALSE(v.empty());
  EXPECT_EQ(v.type(), CV_32FC1);
  FrangiParams p;
  p.sigmas = {1.5f, 2.5f};
  p.polarity = Polarity::Dark;
  p.cAuto = true;  // strand frangi's default c
  auto be = cpu::create();
  const auto ref = segment(*be, io::toGrey(scene_), p);
  EXPECT_EQ(test::maxAbsDiff(io::fromMat(v), ref.vesselness), 0.0f);
  const Image d = io::readFloatTiffFile(path("d.tif"));
  EXPECT_EQ(d.channels(), 2);
  EXPECT_EQ(test::maxAbsDiff(d, ref.direction), 0.0f);
  EXPECT_EQ(test::maxAbsDiff(io::readFloatTiffFile(path("s.tif")), ref.scale), 0.0f);
}

TEST_F(Cli, BlurredDirectionIsWrittenWithBlur) {
  const CliRun r =
      run("frangi " + path("scene.png") + " " + path("v.tif") + " --backend cpu --sigma 2 --blur 1.5" +
          " --blur-mode tensor --direction " + path("d.tif"));
  ASSERT_EQ(r.code, 0) << r.err;
  FrangiParams p;
  p.sigmas = {2.0f};
  p.cAuto = true;  // strand frangi's default c
  auto be = cpu::create();
  const auto ref = segment(*be, io::toGrey(scene_), p, BlurParams{1.5f, BlurMode::Tensor});
  EXPECT_EQ(test::maxAbsDiff(io::readFloatTiffFile(path("d.tif")), ref.blurred), 0.0f);
}

TEST_F(Cli, SixteenBitAndColourInputs) {
  cv::Mat u16;
  scene_.convertTo(u16, CV_16U, 257.0);
  cv::imwrite(path("s16.png"), u16);
  ASSERT_EQ(run("frangi " + path("s16.png") + " " + path("a.tif") + " --backend cpu").code, 0);
  ASSERT_EQ(run("frangi " + path("scene.png") + " " + path("b.tif") + " --backend cpu").code, 0);
  // 8-bit x 257 / 65535 == 8-bit / 255 up to float rounding: the same V, which
  // (c = auto, the default) reaches ~0.9, to a few ulps.
  EXPECT_LT(test::maxAbsDiff(io::readFloatTiffFile(path("a.tif")), io::readFloatTiffFile(path("b.tif"))),
            2e-6f);
  cv::Mat bgr;
  cv::cvtColor(scene_, bgr, cv::COLOR_GRAY2BGR);
  cv::imwrite(path("c.png"), bgr);
  EXPECT_EQ(run("frangi " + path("c.png") + " " + path("c.tif") + " --backend cpu --channel 1").code, 0);
}

TEST_F(Cli, BadInputGivesExitCodeTwoAndOneLine) {
  const std::string in = path("scene.png"), out = path("o.tif");
  expectBadInput("frangi " + path("missing.png") + " " + out, "no such file");
  std::ofstream(path("corrupt.png")) << "this is not a png";
  expectBadInput("frangi " + path("corrupt.png") + " " + out, "cannot read image");
  expectBadInput("frangi " + in + " /nonexistent-dir/o.tif --backend cpu", "cannot open for writing");
  expectBadInput("frangi " + in + " " + path("o.png"), ".tif");
  expectBadInput("frangi " + in + " " + out + " --sigma 0", "sigma");
  expectBadInput("frangi " + in + " " + out + " --sigma -1", "sigma");
  expectBadInput("frangi " + in + " " + out + " --sigma 20", "larger than");
  expectBadInput("frangi " + in + " " + out + " --sigma abc", "expected a number");
  expectBadInput("frangi " + in + " " + out + " --beta 0", "beta");
  expectBadInput("frangi " + in + " " + out + " --c -3", "c must be positive");
  expectBadInput("frangi " + in + " " + out + " --blur 0", "blur sigma");
  expectBadInput("frangi " + in + " " + out + " --blur-mode tensor", "--blur");
  expectBadInput("frangi " + in + " " + out + " --bright --dark", "either");
  expectBadInput("frangi " + in + " " + out + " --frobnicate", "unknown option");
  expectBadInput("frangi " + in, "expected INPUT and OUTPUT");
  expectBadInput("frangi " + in + " " + out + " --backend metal", "unknown backend");
  expectBadInput("frangi " + in + " " + out + " --backend cpu --device no-such-gpu", "no-such-gpu");
  expectBadInput("frangi " + in + " " + out + " --channel 5", "channel");
  // Non-finite and unsupported pixel types.
  cv::Mat nan(40, 40, CV_32F, cv::Scalar(0.5));
  nan.at<float>(3, 4) = std::numeric_limits<float>::quiet_NaN();
  cv::imwrite(path("nan.tif"), nan);
  expectBadInput("frangi " + path("nan.tif") + " " + out + " --backend cpu", "non-finite");
  cv::Mat f64(40, 40, CV_64F, cv::Scalar(0.5));
  cv::imwrite(path("f64.tif"), f64);
  expectBadInput("frangi " + path("f64.tif") + " " + out + " --backend cpu", "unsupported pixel type");
  expectBadInput("bench frangi --backend cpu --size 0x10 --json", "positive");
  expectBadInput("bench nothing --backend cpu --json", "unknown stage");
  expectBadInput("nosuchcommand", "unknown command");
}

TEST_F(Cli, FallbackOnlyWhenAsked) {
  // An absent device is an error, unless --fallback is given.
  expectBadInput("frangi " + path("scene.png") + " " + path("o.tif") + " --backend vulkan --device zzz-none",
                 "zzz-none");
  const CliRun r = run("frangi " + path("scene.png") + " " + path("o.tif") +
                       " --backend vulkan --device zzz-none --fallback");
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("fell back to cpu"), std::string::npos) << r.err;
}

TEST_F(Cli, InfoAndBenchPrintJson) {
  const CliRun info = run("info --json");
  ASSERT_EQ(info.code, 0) << info.err;
  const io::Json infoJson = io::Json::parse(info.out, nullptr, false);
  ASSERT_FALSE(infoJson.is_discarded()) << info.out;
  ASSERT_TRUE(infoJson.contains("backends")) << info.out;
  ASSERT_TRUE(infoJson.at("backends").is_array()) << info.out;
  std::size_t devices = 0;
  for (const io::Json& backend : infoJson.at("backends")) {
    for (const io::Json& device : backend.at("devices")) {
      EXPECT_TRUE(device.contains("subgroup_size")) << device.dump();
      ++devices;
    }
  }
  EXPECT_GE(devices, 1u) << info.out;  // the cpu backend's device at least
  // The stages come from the registry, each with its parameters and benchmarks.
  ASSERT_TRUE(infoJson.contains("stages")) << info.out;
  ASSERT_EQ(infoJson.at("stages").size(), stageRegistry().size()) << info.out;
  for (std::size_t i = 0; i < stageRegistry().size(); ++i) {
    const io::Json& st = infoJson.at("stages").at(i);
    EXPECT_EQ(st.value("name", ""), stageRegistry()[i].name);
    EXPECT_EQ(st.at("params").size(), stageRegistry()[i].params.size()) << st.dump();
    EXPECT_EQ(st.at("benchmarks").size(), stageRegistry()[i].benches.size()) << st.dump();
  }
  const CliRun b = run("bench frangi --backend cpu --size 96x64 --frames 3 --json");
  ASSERT_EQ(b.code, 0) << b.err;
  const io::Json bench = io::Json::parse(b.out, nullptr, false);
  ASSERT_FALSE(bench.is_discarded()) << b.out;
  for (const char* field :
       {"stage", "backend", "device", "width", "height", "frames", "median_ms", "p90_ms", "mpix_per_s"}) {
    EXPECT_TRUE(bench.contains(field)) << field << " in " << b.out;
  }
  EXPECT_EQ(bench.value("frames", io::Json()), 3) << b.out;
  const CliRun w = run("bench segment --backend cpu --size 96x64 --frames 2 --wall --json");
  ASSERT_EQ(w.code, 0) << w.err;
  const io::Json wall = io::Json::parse(w.out, nullptr, false);
  ASSERT_FALSE(wall.is_discarded()) << w.out;
  EXPECT_EQ(wall.value("timing", io::Json()), "wall") << w.out;
}
