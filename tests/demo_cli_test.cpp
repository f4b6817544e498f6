// strand demo and scripts/demo-report: the whole system on the generated
// clip, on every backend this machine has, with report.json and the
// self-contained report.html drawn from it.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "strand/io/json.hpp"
#include "support/cli_fixture.hpp"

namespace strand::test {
namespace {

namespace fs = std::filesystem;

class DemoCli : public CliFixture {
 protected:
  DemoCli() : CliFixture("strand_demo_") {}
  // A small demo: 128x96, 2 timed frames and 1 timed flow pair per backend.
  io::Json runSmallDemo() {
    const CliRun r =
        run("demo --out " + path("demo") + " --size 128x96 --frames 2 --flow-pairs 1 --warmup 1");
    EXPECT_EQ(r.code, 0) << r.err << r.out;
    std::ifstream f(dir_ / "demo" / "report.json");
    return io::Json::parse(f, nullptr, false);
  }
};

TEST_F(DemoCli, RunsEveryBackendOrSaysWhyNot) {
  const io::Json report = runSmallDemo();
  ASSERT_FALSE(report.is_discarded());
  ASSERT_EQ(report.at("backends").size(), 3u);
  int ran = 0;
  for (const auto& b : report.at("backends")) {
    const std::string status = b.at("status");
    ASSERT_TRUE(status == "ran" || status == "skipped") << b.dump();
    if (status == "skipped") {
      EXPECT_FALSE(b.at("why").get<std::string>().empty()) << b.dump();
    } else {
      ++ran;
      EXPECT_FALSE(b.at("device").at("name").get<std::string>().empty());
    }
  }
  // One segmentation and one flow run per backend that ran, cpu first.
  ASSERT_EQ(static_cast<int>(report.at("segmentation").size()), ran);
  ASSERT_EQ(static_cast<int>(report.at("flow").size()), ran);
  EXPECT_EQ(report.at("segmentation").at(0).at("backend"), "cpu");
  for (const auto& s : report.at("segmentation")) {
    EXPECT_EQ(s.at("width"), 128);
    EXPECT_EQ(s.at("frames"), 2);
    EXPECT_EQ(s.at("series").at("latency_ms").size(), 2u);
    EXPECT_GT(s.at("latency_median_ms").get<double>(), 0.0);
    for (const char* p : {"overlay", "direction", "overlay_video"})
      EXPECT_TRUE(fs::exists(dir_ / "demo" / s.at("pictures").at(p).get<std::string>())) << p;
  }
  // The generated flow pair moves by a known rotation, zoom and shift; every
  // backend recovers it (the stage's accuracy on such pairs is ~0.03 px).
  for (const auto& f : report.at("flow")) {
    EXPECT_EQ(f.at("width"), 64);
    ASSERT_TRUE(f.contains("epe_mean_px")) << f.dump();
    EXPECT_LT(f.at("epe_mean_px").get<double>(), 0.2) << f.at("backend");
  }
  // The trackers are parts of the report even before they run.
  bool sawSegmentation = false;
  for (const auto& p : report.at("parts")) {
    if (p.at("part") == "segmentation") sawSegmentation = p.at("status") == "ran";
    if (p.at("status") == "skipped") {
      EXPECT_FALSE(p.at("why").get<std::string>().empty()) << p.dump();
    }
  }
  EXPECT_TRUE(sawSegmentation);
  // strand validate's comparisons ran on every backend (skipped ones say why).
  ASSERT_EQ(report.at("validation").size(), 3u);
  for (const auto& v : report.at("validation")) {
    if (v.value("skipped", false)) continue;
    EXPECT_TRUE(v.at("pass").get<bool>()) << v.dump();
    EXPECT_GE(v.at("records").size(), 8u) << v.dump();
  }
  EXPECT_TRUE(report.at("pass").get<bool>());
  EXPECT_EQ(report.at("parameters").at("frangi").at("polarity"), "dark");
  for (const char* f : {"input.avi", "input.png", "cpu_vesselness.tif", "cpu_direction.tif", "cpu_flow.png"})
    EXPECT_TRUE(fs::exists(dir_ / "demo" / f)) << f;
}

// A deliberately wrong tolerance makes a GPU backend fail its validation:
// exit 3, and the report still written, saying so.
TEST_F(DemoCli, FailingValidationEndsWithExit3) {
  const CliRun r = run("demo --json --tolerance-scale 1e-9 --out " + path("demo") +
                       " --size 128x96 --frames 1 --flow-pairs 1 --warmup 1");
  const io::Json report = io::Json::parse(r.out, nullptr, false);
  ASSERT_FALSE(report.is_discarded()) << r.err;
  bool gpu = false;
  for (const auto& b : report.at("backends"))
    gpu = gpu || (b.at("backend") != "cpu" && b.at("status") == "ran");
  if (!gpu) GTEST_SKIP() << "no Vulkan or OpenCL device: cpu against itself differs by exactly 0";
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_FALSE(report.at("pass").get<bool>());
  EXPECT_TRUE(fs::exists(dir_ / "demo" / "report.json"));
}

TEST_F(DemoCli, ReportPageIsSelfContained) {
  if (std::system("/usr/bin/python3 -c 'import matplotlib' >/dev/null 2>&1") != 0)
    GTEST_SKIP() << "Debian's python3-matplotlib is not installed (scripts/install-deps installs it)";
  ASSERT_FALSE(runSmallDemo().is_discarded());
  const std::string script = std::string(std::getenv("STRAND_SOURCE_DIR")) + "/scripts/demo-report";
  const CliRun r = runCommand("/usr/bin/python3 " + script + " " + path("demo"), dir_);
  ASSERT_EQ(r.code, 0) << r.err;
  std::ifstream f(dir_ / "demo" / "report.html");
  std::stringstream page;
  page << f.rdbuf();
  const std::string html = page.str();
  for (const char* s : {"What ran", "Devices", "Validation", "Segmentation", "Optical flow", "<svg",
                        "data:image/png;base64,", "skipped"})
    EXPECT_NE(html.find(s), std::string::npos) << s;
  // Nothing is fetched when the page opens: no remote or file references.
  for (const char* s : {"src=\"http", "src='http", "src=\"file:", "<script src"})
    EXPECT_EQ(html.find(s), std::string::npos) << s;
}

TEST_F(DemoCli, ReportScriptNamesAMissingReport) {
  const std::string script = std::string(std::getenv("STRAND_SOURCE_DIR")) + "/scripts/demo-report";
  if (std::system("/usr/bin/python3 -c 'import matplotlib' >/dev/null 2>&1") != 0)
    GTEST_SKIP() << "Debian's python3-matplotlib is not installed";
  const CliRun r = runCommand("/usr/bin/python3 " + script + " " + path("nothing-here"), dir_);
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.err.find("report.json"), std::string::npos) << r.err;
}

TEST_F(DemoCli, BadInputIsNamed) {
  expectBadInput("demo --out " + path("d") + " --frames 0", "--frames");
  expectBadInput("demo --out " + path("d") + " --size 8x8", "--size");
  expectBadInput("demo --out " + path("d") + " --input " + path("missing.avi"), "missing.avi");
}

}  // namespace
}  // namespace strand::test
