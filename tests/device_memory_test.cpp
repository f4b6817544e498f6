// Device memory (issue 13): every allocation is checked against what the
// device allows before the driver sees it, so a frame too large for the
// device is an InvalidArgument naming the size and the limit (exit 2 from
// the command line), never an abort inside lavapipe or PoCL. The engine's
// count of live device bytes goes back to where it was once buffers are gone.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <limits>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <string>

#include "core/device_memory_budget.hpp"
#include "strand/pipeline.hpp"
#include "strand/stages.hpp"
#include "support/cli_fixture.hpp"
#include "support/test_support.hpp"

namespace strand {
namespace {

using test::availableBackends;
using test::errorOf;
using test::makeBackend;

// The smallest of the budget's limits: the first a large buffer breaks.
const DeviceMemoryLimit& tightestLimit(const DeviceMemoryBudget& budget) {
  const DeviceMemoryLimit* best = nullptr;
  for (const DeviceMemoryLimit& l : budget.limits()) {
    if (l.bytes == 0) continue;
    if (best == nullptr || l.bytes < best->bytes) best = &l;
  }
  if (best == nullptr) throw Error(ErrorCode::Internal, "test", "budget without limits");
  return *best;
}

Image ridgeImage(int w, int h) {
  Image img(w, h, 1);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) img.row(y)[x] = std::abs(y - h / 2 - (x % 17)) < 3 ? 0.9f : 0.1f;
  return img;
}

Image vesselnessOf(Backend& backend, const Image& img) {
  PipelineOptions o;
  o.readback = {"vesselness"};
  Pipeline p(backend, img.width(), img.height(), o);
  p.add(makeFrangiStage({}));
  return p.wait(p.submit(img)).outputs.at("vesselness");
}

TEST(DeviceMemory, EveryBackendCountsItsLiveBuffers) {
  for (BackendKind kind : availableBackends()) {
    SCOPED_TRACE(toString(kind));
    std::string why;
    auto backend = makeBackend(kind, &why);
    ASSERT_NE(backend, nullptr) << why;
    const DeviceMemoryBudget* budget = deviceMemoryBudget(*backend);
    ASSERT_NE(budget, nullptr);
    EXPECT_FALSE(budget->limits().empty());
    const std::uint64_t before = budget->liveBytes();
    const std::uint64_t buffersBefore = budget->liveAllocations();
    {
      Buffer a = backend->createBuffer(4096);
      Buffer b = backend->createBuffer(1000);
      EXPECT_EQ(budget->liveBytes(), before + 4096 + 1000);
      EXPECT_GE(budget->peakBytes(), before + 5096);
      EXPECT_EQ(budget->liveAllocations(), buffersBefore + 2);
      Buffer copy = a;  // copies share one allocation
      EXPECT_EQ(budget->liveBytes(), before + 5096);
    }
    EXPECT_EQ(budget->liveBytes(), before);
    EXPECT_EQ(budget->liveAllocations(), buffersBefore);
  }
}

TEST(DeviceMemory, ABufferBeyondTheDevicesLimitIsRefusedNamingTheSizeAndTheLimit) {
  for (BackendKind kind : availableBackends()) {
    SCOPED_TRACE(toString(kind));
    std::string why;
    auto backend = makeBackend(kind, &why);
    ASSERT_NE(backend, nullptr) << why;
    const DeviceMemoryBudget& budget = *deviceMemoryBudget(*backend);
    const DeviceMemoryLimit& limit = tightestLimit(budget);
    ASSERT_LT(limit.bytes, std::numeric_limits<std::size_t>::max() - 8);
    const std::uint64_t tooMany = (limit.bytes + 8) / 4 * 4;
    const std::string msg = errorOf([&] { backend->createBuffer(static_cast<std::size_t>(tooMany)); },
                                    ErrorCode::InvalidArgument);
    EXPECT_NE(msg.find(std::to_string(tooMany) + " bytes"), std::string::npos) << msg;
    EXPECT_NE(msg.find(limit.name + " of " + std::to_string(limit.bytes) + " bytes"), std::string::npos)
        << msg;
    EXPECT_NE(msg.find(backend->info().name), std::string::npos) << msg;
    EXPECT_EQ(budget.liveBytes(), 0u) << "a refused buffer holds nothing";
    EXPECT_EQ(budget.liveAllocations(), 0u);
  }
}

TEST(DeviceMemory, ThePerBufferLimitsAreTheDriversOwn) {
  for (BackendKind kind : availableBackends()) {
    SCOPED_TRACE(toString(kind));
    std::string why;
    auto backend = makeBackend(kind, &why);
    ASSERT_NE(backend, nullptr) << why;
    std::vector<std::string> names;
    for (const DeviceMemoryLimit& l : deviceMemoryBudget(*backend)->limits()) {
      EXPECT_GT(l.bytes, 0u) << l.name;
      names.push_back(l.name);
    }
    const auto has = [&](const std::string& n) {
      return std::find(names.begin(), names.end(), n) != names.end();
    };
    if (kind == BackendKind::Vulkan) {
      EXPECT_TRUE(has("maxMemoryAllocationSize"));
      EXPECT_TRUE(has("maxStorageBufferRange"));
      EXPECT_TRUE(has("the largest device-local heap"));
    }
    if (kind == BackendKind::OpenCL) {
      EXPECT_TRUE(has("CL_DEVICE_MAX_MEM_ALLOC_SIZE"));
      EXPECT_TRUE(has("CL_DEVICE_GLOBAL_MEM_SIZE"));
    }
    EXPECT_TRUE(kind != BackendKind::Cpu || has("the host's physical memory"));
  }
}

// A frame whose ports exceed the per-buffer limit fails at its first submit
// with an InvalidArgument; the backend then runs a small frame exactly as
// before. Only where the limit is small enough to build such a frame here
// (lavapipe: maxStorageBufferRange, 128 MiB).
TEST(DeviceMemory, APipelineTooLargeForTheDeviceFailsCleanlyAndTheBackendStillWorks) {
  bool ran = false;
  for (BackendKind kind : availableBackends()) {
    SCOPED_TRACE(toString(kind));
    std::string why;
    auto backend = makeBackend(kind, &why);
    ASSERT_NE(backend, nullptr) << why;
    const DeviceMemoryBudget& budget = *deviceMemoryBudget(*backend);
    const DeviceMemoryLimit& limit = tightestLimit(budget);
    constexpr std::uint64_t kMaxHostBytes = 200u << 20;
    if (limit.bytes + 4096 * 4 > kMaxHostBytes) {
      std::printf("[ note ] %s: %s is %llu bytes, too large to exceed with a test frame\n", toString(kind),
                  limit.name.c_str(), static_cast<unsigned long long>(limit.bytes));
      continue;
    }
    ran = true;
    const Image small = ridgeImage(128, 96);
    const Image before = vesselnessOf(*backend, small);
    const int w = 4096, h = static_cast<int>(limit.bytes / (4u * w)) + 1;  // one float more than the limit
    {
      PipelineOptions o;
      o.readback = {"vesselness"};
      Pipeline p(*backend, w, h, o);
      p.add(makeFrangiStage({}));
      const Image big(w, h, 1, 0.5f);
      const std::string msg = errorOf([&] { p.submit(big); }, ErrorCode::InvalidArgument);
      EXPECT_NE(msg.find(limit.name), std::string::npos) << msg;
      EXPECT_NE(msg.find("too large for this device"), std::string::npos) << msg;
    }
    EXPECT_EQ(budget.liveBytes(), 0u) << "the failed pipeline left buffers behind";
    const Image after = vesselnessOf(*backend, small);
    EXPECT_EQ(test::maxAbsDiff(before, after), 0.0f);
  }
  if (!ran) GTEST_SKIP() << "no backend with a per-buffer limit under 200 MiB";
}

class DeviceMemoryCli : public test::CliFixture {
 protected:
  DeviceMemoryCli() : CliFixture("strand_device_memory_") {}
};

// Issue 13, item 5: at 16000x16000 PoCL aborted (SIGABRT) and lavapipe exited
// 1 (docs/reliability.md has those runs; they take minutes here). A 6000x6000
// frame shows the same: lavapipe refuses its 144 MB storage buffers
// (maxStorageBufferRange), and PoCL, whose limits are larger than this
// machine should spend on a test, runs under an address-space limit of
// 2.5 GB, under which it asserted in pocl_create_migration_commands and
// aborted before the budget left room for the host's copies.
TEST_F(DeviceMemoryCli, AFrameTooLargeForTheDeviceIsExit2AndOneLineOnEveryGpuBackend) {
  const std::string png = path("big.png");
  {
    cv::Mat zeros(6000, 6000, CV_8UC1, cv::Scalar(0));
    ASSERT_TRUE(cv::imwrite(png, zeros, {cv::IMWRITE_PNG_COMPRESSION, 1}));
  }
  const std::string args = "frangi " + png + " " + path("v.tif") + " --backend ";
  bool ran = false;
  for (BackendKind kind : availableBackends()) {
    if (kind == BackendKind::Cpu) continue;
    ran = true;
    SCOPED_TRACE(toString(kind));
    if (kind == BackendKind::Vulkan) {
      expectBadInput(args + "vulkan", "maxStorageBufferRange");
    } else {
      const test::CliRun r = test::runCommand("ulimit -v 2500000; " + binary_ + " " + args + "opencl", dir_);
      EXPECT_EQ(r.code, 2) << r.err;
      EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
      EXPECT_NE(r.err.find("ulimit -v"), std::string::npos) << r.err;
      EXPECT_NE(r.err.find("too large for this device"), std::string::npos) << r.err;
    }
    EXPECT_FALSE(std::filesystem::exists(path("v.tif")));
  }
  if (!ran) GTEST_SKIP() << "no GPU backend here";
}

}  // namespace
}  // namespace strand
