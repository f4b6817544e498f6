// strand validate: every stage against the cpu reference on each backend,
// its exit codes (0 pass, 3 a stage fails, 2 bad input), the JSON report,
// and that the check can fail (--tolerance-scale).
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <set>

#include "strand/device.hpp"
#include "strand/io/json.hpp"
#include "support/cli_fixture.hpp"

using namespace strand;
using namespace strand::test;

namespace {

class ValidateCli : public CliFixture {
 protected:
  ValidateCli() : CliFixture("strand_validate_") {}
};

bool hasDevice(BackendKind kind) {
  std::string why;
  const bool found = !enumerateDevices(kind, &why).empty();
  if (!found) std::printf("[ info ] %s unavailable: %s\n", toString(kind), why.c_str());
  return found;
}

// A 96x64 grey picture of dark lines on a light background.
std::string writeLines(const std::string& file) {
  cv::Mat m(64, 96, CV_8U, cv::Scalar(200));
  cv::line(m, {5, 10}, {90, 50}, cv::Scalar(40), 2);
  cv::line(m, {20, 60}, {70, 3}, cv::Scalar(60), 3);
  cv::circle(m, {48, 32}, 20, cv::Scalar(80), 1);
  EXPECT_TRUE(cv::imwrite(file, m));
  return file;
}

io::Json parseJson(const CliRun& r) {
  try {
    return io::Json::parse(r.out);
  } catch (const std::exception& e) {
    ADD_FAILURE() << "not JSON: " << e.what() << "\n" << r.out;
    return {};
  }
}

void expectPasses(const CliRun& r, const std::string& backend) {
  EXPECT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find(backend + ": pass (14 of 14 pass)"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("FAIL"), std::string::npos) << r.out;
}

}  // namespace

TEST_F(ValidateCli, PassesOnCpu) {
  expectPasses(run("validate --backend cpu"), "cpu");
}

TEST_F(ValidateCli, PassesOnVulkan) {
  if (!hasDevice(BackendKind::Vulkan)) GTEST_SKIP() << "no Vulkan device (lavapipe absent)";
  expectPasses(run("validate --backend vulkan"), "vulkan");
}

TEST_F(ValidateCli, PassesOnOpenCL) {
  if (!hasDevice(BackendKind::OpenCL)) GTEST_SKIP() << "no OpenCL device (PoCL absent)";
  expectPasses(run("validate --backend opencl"), "opencl");
}

TEST_F(ValidateCli, PassesOnAnImageWithTheUsersParameters) {
  const std::string image = writeLines(path("lines.png"));
  const CliRun r = run("validate --backend cpu --input " + image +
                       " --dark --c auto --sigmas 1,2 --blur 2 --blur-mode tensor --outer 2 --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const io::Json j = parseJson(r);
  EXPECT_EQ(j["input"]["width"], 96);
  EXPECT_EQ(j["input"]["source"], image);
  const io::Json& records = j["backends"][0]["records"];
  bool sawTensor = false;
  for (const auto& rec : records) {
    EXPECT_NE(rec["stage"], "blur_sign") << "--blur-mode tensor runs only the tensor blur";
    if (rec["stage"] == "blur_tensor") {
      sawTensor = true;
      EXPECT_EQ(rec["params"]["blur"]["sigma"], 2.0);
      EXPECT_EQ(rec["params"]["polarity"], "dark");
      EXPECT_EQ(rec["params"]["c"], "auto");
      EXPECT_EQ(rec["params"]["sigmas"], io::Json::parse("[1.0, 2.0]"));
    }
    if (rec["stage"] == "flow") {
      EXPECT_EQ(rec["params"]["outer"], 2);
    }
  }
  EXPECT_TRUE(sawTensor) << r.out;
}

TEST_F(ValidateCli, JsonHasPerStageRecordsWithTheirParametersAndTheDevice) {
  const CliRun r = run("validate --backend cpu --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const io::Json j = parseJson(r);
  EXPECT_EQ(j["pass"], true);
  EXPECT_EQ(j["tolerance_scale"], 1.0);
  ASSERT_EQ(j["backends"].size(), 1u);
  const io::Json& b = j["backends"][0];
  EXPECT_EQ(b["backend"], "cpu");
  for (const char* key : {"name", "driver", "api", "subgroup_size", "fp16", "fp64", "float_atomics"})
    EXPECT_TRUE(b["device"].contains(key)) << key;
  std::set<std::string> stages;
  for (const auto& rec : b["records"]) {
    stages.insert(rec["stage"].get<std::string>());
    for (const char* key : {"metric", "unit", "measured", "tolerance", "pass", "params"})
      EXPECT_TRUE(rec.contains(key)) << key;
    EXPECT_EQ(rec["params"]["backend"], "cpu");
    EXPECT_TRUE(rec["params"].contains("device"));
    EXPECT_GT(rec["tolerance"].get<double>(), -1.0);
    if (rec["stage"].get<std::string>().rfind("frangi", 0) == 0) {
      EXPECT_TRUE(rec["params"]["sigmas"].is_array());
      EXPECT_EQ(rec["params"]["polarity"], "bright");
      EXPECT_TRUE(rec["params"]["blur"].is_null());
    }
  }
  const std::set<std::string> want{"frangi_single", "frangi_multi", "blur_sign", "blur_tensor", "flow",
                                   "remap",         "project",      "deproject", "reproject"};
  EXPECT_EQ(stages, want);
}

TEST_F(ValidateCli, ATinyToleranceScaleMakesAGpuBackendFail) {
  // The GPU backends differ from the cpu by rounding (non-zero on lavapipe
  // and PoCL for Frangi), so a tolerance of 1e-9 of the documented one fails.
  for (BackendKind kind : {BackendKind::Vulkan, BackendKind::OpenCL}) {
    if (!hasDevice(kind)) continue;
    const CliRun r =
        run(std::string("validate --backend ") + toString(kind) + " --tolerance-scale 1e-9 --json");
    EXPECT_EQ(r.code, 3) << r.out << r.err;
    const io::Json j = parseJson(r);
    EXPECT_EQ(j["pass"], false);
    int failed = 0;
    for (const auto& rec : j["backends"][0]["records"]) {
      if (rec["pass"] == false) {
        ++failed;
        EXPECT_GT(rec["measured"].get<double>(), rec["tolerance"].get<double>());
      }
    }
    EXPECT_GT(failed, 0);
    return;
  }
  GTEST_SKIP() << "no GPU backend driver present (lavapipe/PoCL absent)";
}

TEST_F(ValidateCli, AllSkipsBackendsWithoutAMatchingDevice) {
  if (!hasDevice(BackendKind::Vulkan)) GTEST_SKIP() << "no Vulkan device (lavapipe absent)";
  // Only lavapipe's name holds "llvmpipe": cpu and opencl are skipped, with the reason.
  const CliRun r = run("validate --backend all --device llvmpipe --json");
  EXPECT_EQ(r.code, 0) << r.err;
  const io::Json j = parseJson(r);
  ASSERT_EQ(j["backends"].size(), 3u);
  EXPECT_EQ(j["backends"][0]["backend"], "cpu");
  EXPECT_EQ(j["backends"][0]["skipped"], true);
  EXPECT_NE(j["backends"][0]["reason"].get<std::string>().find("llvmpipe"), std::string::npos);
  EXPECT_EQ(j["backends"][1]["backend"], "vulkan");
  EXPECT_EQ(j["backends"][1]["pass"], true);
  EXPECT_EQ(j["backends"][2]["skipped"], true);
}

TEST_F(ValidateCli, BadInputExitsTwo) {
  expectBadInput("validate --backend nosuch", "nosuch");
  expectBadInput("validate --backend cpu --input " + path("missing.png"), "missing.png");
  std::filesystem::create_directories(path("frames"));
  writeLines(path("frames/a.png"));
  writeLines(path("frames/b.png"));
  expectBadInput("validate --backend cpu --input " + path("frames"), "one image");
  expectBadInput("validate --backend cpu --tolerance-scale 0", "--tolerance-scale");
  expectBadInput("validate --backend cpu --size 8x8", "--size");
  expectBadInput("validate --backend cpu --sigma 40", "sigma");
  expectBadInput("validate --backend all --device no-such-device", "no-such-device");
  // An explicitly requested backend that has no such device is bad input, not a skip.
  expectBadInput("validate --backend vulkan --device no-such-device", "vulkan");
}
