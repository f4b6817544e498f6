// The OpenCL backend on whatever OpenCL >= 1.2 device is present (PoCL in CI).
// Skips only when enumerate() finds no device, printing why.
#include <gtest/gtest.h>

#include <CL/cl.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "strand/backend.hpp"
#include "strand/error.hpp"
#include "strand/opencl_interop.hpp"

namespace strand {
namespace {

class OpenCLBackend : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string why;
    devices_ = opencl::enumerate(&why);
    if (devices_.empty()) GTEST_SKIP() << "no OpenCL device: " << why;
    backend_ = opencl::create(0);
    ASSERT_NE(backend_, nullptr);
  }

  bool hasEntry(const std::string& name) const {
    for (const auto& e : backend_->programEntries()) {
      if (e == name) return true;
    }
    return false;
  }

  std::vector<float> randomFloats(std::size_t n, unsigned seed) const {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> dist(-1000.0f, 1000.0f);
    std::vector<float> v(n);
    for (auto& x : v) x = dist(rng);
    return v;
  }

  std::vector<DeviceInfo> devices_;
  std::unique_ptr<Backend> backend_;
};

Dispatch affine(const Buffer& src, const Buffer& dst, int n, float a, float b) {
  Dispatch d;
  d.program = "image_ops";
  d.entry = "affine";
  d.buffers = {src, dst};
  d.scalars = {ScalarArg::i32(n), ScalarArg::f32(a), ScalarArg::f32(b)};
  d.global = {static_cast<std::uint32_t>(n), 1};
  d.local = {64, 1};
  return d;
}

template <typename F>
ErrorCode codeOf(F&& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.code();
  }
  ADD_FAILURE() << "no strand::Error thrown";
  return ErrorCode::Internal;
}

TEST_F(OpenCLBackend, EnumerateFindsANamedDevice) {
  for (std::size_t i = 0; i < devices_.size(); ++i) {
    const DeviceInfo& d = devices_[i];
    EXPECT_EQ(d.backend, BackendKind::OpenCL);
    EXPECT_EQ(d.index, static_cast<int>(i));
    EXPECT_FALSE(d.name.empty());
    EXPECT_FALSE(d.driver.empty());
    EXPECT_EQ(d.api.rfind("OpenCL ", 0), 0u) << d.api;
    EXPECT_GT(d.globalMemoryBytes, 0u);
    EXPECT_GT(d.maxWorkgroupInvocations, 0u);
    EXPECT_GT(d.sharedMemoryBytes, 0u);
    EXPECT_GT(d.computeUnits, 0u);
    std::cout << "#" << d.index << " " << d.name << " | " << d.driver << " | " << d.api << " | "
              << toString(d.type) << " | fp16=" << d.fp16 << " fp64=" << d.fp64
              << " floatAtomics=" << d.floatAtomics << " wg=" << d.maxWorkgroupInvocations
              << " local=" << d.sharedMemoryBytes << " CUs=" << d.computeUnits << "\n";
  }
  const DeviceInfo& info = backend_->info();
  EXPECT_EQ(backend_->kind(), BackendKind::OpenCL);
  EXPECT_EQ(info.name, devices_[0].name);
  std::cout << "backend subgroupSize (preferred work-group multiple) = " << info.subgroupSize << "\n";
}

TEST_F(OpenCLBackend, CreateWithBadIndexIsBackendUnavailable) {
  EXPECT_EQ(codeOf([] { (void)opencl::create(9999); }), ErrorCode::BackendUnavailable);
  EXPECT_EQ(codeOf([] { (void)opencl::create(-1); }), ErrorCode::BackendUnavailable);
}

TEST_F(OpenCLBackend, UploadDownloadRoundTripIsExact) {
  for (std::size_t n : {std::size_t{1}, std::size_t{1000}, std::size_t{1} << 20}) {
    const auto data = randomFloats(n, static_cast<unsigned>(n));
    Buffer buf = backend_->createBuffer(n * sizeof(float));
    EXPECT_EQ(buf.bytes(), n * sizeof(float));
    std::vector<float> back(n, 0.0f);
    auto list = backend_->createCommandList();
    auto staging = data;
    list->upload(buf, staging.data(), n * sizeof(float));
    std::fill(staging.begin(), staging.end(), -1.0f);  // upload copied already
    list->download(buf, back.data(), n * sizeof(float));
    list->submit();
    list->wait();
    EXPECT_EQ(std::memcmp(back.data(), data.data(), n * sizeof(float)), 0) << n << " floats";
  }
}

TEST_F(OpenCLBackend, FillSetsEveryWord) {
  const std::size_t words = 4099;
  Buffer buf = backend_->createBuffer(words * 4);
  std::vector<std::uint32_t> back(words, 0);
  auto list = backend_->createCommandList();
  list->fill(buf, 0xDEADBEEFu);
  list->download(buf, back.data(), words * 4);
  list->submit();
  list->wait();
  for (std::size_t i = 0; i < words; ++i) ASSERT_EQ(back[i], 0xDEADBEEFu) << "word " << i;

  // A float pattern, then a partial upload over it.
  float one = 1.0f;
  std::uint32_t bits = 0;
  std::memcpy(&bits, &one, 4);
  list->reset();
  list->fill(buf, bits);
  const std::uint32_t head[2] = {7, 8};
  list->upload(buf, head, sizeof(head));
  list->download(buf, back.data(), words * 4);
  list->submit();
  list->wait();
  EXPECT_EQ(back[0], 7u);
  EXPECT_EQ(back[1], 8u);
  for (std::size_t i = 2; i < words; ++i) ASSERT_EQ(back[i], bits) << "word " << i;
}

TEST_F(OpenCLBackend, TwoCommandListsInFlight) {
  if (!hasEntry("image_ops/affine")) GTEST_SKIP() << "kernels/image_ops.cl is not embedded";
  const int n = 100003;
  const auto input = randomFloats(static_cast<std::size_t>(n), 5);
  struct Frame {
    Buffer src, dst;
    std::unique_ptr<CommandList> list;
    std::vector<float> out;
    float a, b;
  };
  std::array<Frame, 2> frames;
  for (int f = 0; f < 2; ++f) {
    Frame& fr = frames[static_cast<std::size_t>(f)];
    fr.src = backend_->createBuffer(input.size() * 4);
    fr.dst = backend_->createBuffer(input.size() * 4);
    fr.list = backend_->createCommandList();
    fr.out.assign(input.size(), 0.0f);
    fr.a = f == 0 ? 2.0f : -0.5f;
    fr.b = f == 0 ? 1.0f : 3.0f;
  }
  for (int round = 0; round < 3; ++round) {
    for (Frame& fr : frames) {
      fr.list->reset();
      fr.list->beginTimer("frame");
      fr.list->upload(fr.src, input.data(), input.size() * 4);
      fr.list->barrier();
      fr.list->dispatch(affine(fr.src, fr.dst, n, fr.a, fr.b));
      fr.list->barrier();
      fr.list->download(fr.dst, fr.out.data(), fr.out.size() * 4);
      fr.list->endTimer();
      fr.list->submit();  // both lists are in flight before either is waited on
    }
    for (Frame& fr : frames) {
      while (!fr.list->ready()) std::this_thread::yield();
      fr.list->wait();
      fr.list->wait();  // twice is fine
      for (int i = 0; i < n; ++i) {
        ASSERT_EQ(fr.out[static_cast<std::size_t>(i)], input[static_cast<std::size_t>(i)] * fr.a + fr.b) << i;
      }
      ASSERT_EQ(fr.list->timings().size(), 1u);
    }
  }
}

TEST_F(OpenCLBackend, UnknownProgramOrEntryThrows) {
  EXPECT_EQ(codeOf([&] {
              backend_->compile("no_such_program", "main", {16, 16});
            }),
            ErrorCode::InvalidArgument);
  auto list = backend_->createCommandList();
  Dispatch d;
  d.program = "no_such_program";
  d.entry = "main";
  EXPECT_EQ(codeOf([&] { list->dispatch(d); }), ErrorCode::InvalidArgument);
  if (hasEntry("image_ops/affine")) {
    EXPECT_EQ(codeOf([&] {
                backend_->compile("image_ops", "no_such_entry", {16, 16});
              }),
              ErrorCode::InvalidArgument);
  }
}

TEST_F(OpenCLBackend, BadDispatchesThrowAtRecordTime) {
  if (!hasEntry("image_ops/affine")) GTEST_SKIP() << "kernels/image_ops.cl is not embedded";
  Buffer a = backend_->createBuffer(256);
  Buffer b = backend_->createBuffer(256);
  auto list = backend_->createCommandList();
  // Local size over the device limit names both numbers.
  Dispatch big = affine(a, b, 64, 1.0f, 0.0f);
  big.local = {4096, 4096};
  try {
    list->dispatch(big);
    ADD_FAILURE() << "no throw";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::InvalidArgument);
    EXPECT_NE(std::string(e.what()).find("16777216"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(std::to_string(backend_->info().maxWorkgroupInvocations)),
              std::string::npos)
        << e.what();
  }
  Dispatch missing = affine(a, b, 64, 1.0f, 0.0f);
  missing.scalars.pop_back();
  EXPECT_EQ(codeOf([&] { list->dispatch(missing); }), ErrorCode::InvalidArgument);
  Dispatch empty = affine(a, Buffer(), 64, 1.0f, 0.0f);
  EXPECT_EQ(codeOf([&] { list->dispatch(empty); }), ErrorCode::InvalidArgument);
  std::vector<float> host(128);
  EXPECT_EQ(codeOf([&] { list->upload(a, host.data(), 512); }), ErrorCode::InvalidArgument);
  EXPECT_EQ(codeOf([&] { list->hostTask([] {}); }), ErrorCode::Internal);
}

TEST_F(OpenCLBackend, CommandListStateMachine) {
  Buffer buf = backend_->createBuffer(16);
  auto list = backend_->createCommandList();
  EXPECT_EQ(codeOf([&] { list->wait(); }), ErrorCode::Internal);
  EXPECT_EQ(codeOf([&] { list->endTimer(); }), ErrorCode::Internal);
  list->beginTimer("open");
  EXPECT_EQ(codeOf([&] { list->submit(); }), ErrorCode::Internal);
  list->endTimer();
  list->fill(buf, 1);
  list->submit();
  EXPECT_EQ(codeOf([&] { list->fill(buf, 2); }), ErrorCode::Internal);
  EXPECT_EQ(codeOf([&] { list->submit(); }), ErrorCode::Internal);
  list->wait();
  EXPECT_TRUE(list->ready());
  list->reset();
  std::uint32_t word = 0;
  list->fill(buf, 3);
  list->download(buf, &word, 4);
  list->submit();
  list->wait();
  EXPECT_EQ(word, 3u);
  // An empty list submits and waits.
  list->reset();
  list->submit();
  EXPECT_TRUE(list->ready());
  list->wait();
}

TEST_F(OpenCLBackend, TimingsOnePerScope) {
  Buffer buf = backend_->createBuffer(1 << 22);
  std::vector<float> host(1 << 20, 0.5f);
  auto list = backend_->createCommandList();
  list->beginTimer("upload");
  list->upload(buf, host.data(), host.size() * 4);
  list->endTimer();
  list->beginTimer("empty");
  list->endTimer();
  list->beginTimer("outer");
  list->fill(buf, 0);
  list->beginTimer("inner");
  list->download(buf, host.data(), host.size() * 4);
  list->endTimer();
  list->endTimer();
  list->submit();
  list->wait();
  const auto t = list->timings();
  ASSERT_EQ(t.size(), 4u);
  EXPECT_EQ(t[0].label, "upload");
  EXPECT_EQ(t[1].label, "empty");
  EXPECT_EQ(t[2].label, "outer");
  EXPECT_EQ(t[3].label, "inner");
  for (const auto& x : t) EXPECT_GE(x.ms, 0.0) << x.label;
  EXPECT_EQ(t[1].ms, 0.0);
  EXPECT_GE(t[2].ms, t[3].ms);
  EXPECT_EQ(host[12345], 0.0f);
  list->reset();
  EXPECT_TRUE(list->timings().empty());
}

// PoCL compiles OpenCL C only at run time: build every embedded entry here.
TEST_F(OpenCLBackend, EveryEmbeddedEntryCompiles) {
  const auto entries = backend_->programEntries();
  EXPECT_FALSE(entries.empty());
  std::string failures;
  for (const std::string& name : entries) {
    const auto slash = name.find('/');
    ASSERT_NE(slash, std::string::npos) << name;
    try {
      backend_->compile(name.substr(0, slash), name.substr(slash + 1), {16, 16});
    } catch (const Error& e) {
      failures += "\n--- " + name + " [" + toString(e.code()) + "]\n" + e.what();
    }
  }
  EXPECT_TRUE(failures.empty()) << "entries that did not build with local {16,16}:" << failures;
}

TEST_F(OpenCLBackend, AffineDispatch) {
  if (!hasEntry("image_ops/affine")) GTEST_SKIP() << "kernels/image_ops.cl is not embedded";
  for (int n : {1, 63, 64, 1000}) {
    const auto input = randomFloats(static_cast<std::size_t>(n), 11);
    Buffer src = backend_->createBuffer(input.size() * 4);
    Buffer dst = backend_->createBuffer(input.size() * 4);
    std::vector<float> out(input.size(), 0.0f);
    auto list = backend_->createCommandList();
    list->upload(src, input.data(), input.size() * 4);
    list->fill(dst, 0);
    list->beginTimer("affine");
    list->dispatch(affine(src, dst, n, 0.25f, -2.0f));
    list->endTimer();
    list->download(dst, out.data(), out.size() * 4);
    list->submit();
    list->wait();
    for (int i = 0; i < n; ++i) {
      ASSERT_EQ(out[static_cast<std::size_t>(i)], input[static_cast<std::size_t>(i)] * 0.25f - 2.0f) << i;
    }
    ASSERT_EQ(list->timings().size(), 1u);
    EXPECT_GE(list->timings()[0].ms, 0.0);
  }
}

// Lists recorded, submitted and waited on from two threads at once, sharing
// the program cache (the first build of a local size races between them).
TEST_F(OpenCLBackend, ListsOnSeveralThreads) {
  if (!hasEntry("image_ops/affine")) GTEST_SKIP() << "kernels/image_ops.cl is not embedded";
  const int n = 4096;
  const auto input = randomFloats(static_cast<std::size_t>(n), 21);
  std::array<std::string, 2> failures;
  auto work = [&](int t) {
    try {
      Buffer src = backend_->createBuffer(input.size() * 4);
      Buffer dst = backend_->createBuffer(input.size() * 4);
      auto list = backend_->createCommandList();
      std::vector<float> out(input.size());
      for (int round = 0; round < 10; ++round) {
        const float a = static_cast<float>(t + 1);
        const float b = static_cast<float>(round);
        list->reset();
        list->upload(src, input.data(), input.size() * 4);
        Dispatch d = affine(src, dst, n, a, b);
        d.local = {32, 2};  // not built by other tests
        list->dispatch(d);
        list->dispatch(affine(dst, dst, n, 1.0f, 0.0f));  // same kernel twice in one list
        list->download(dst, out.data(), out.size() * 4);
        list->submit();
        list->wait();
        for (int i = 0; i < n; ++i) {
          if (out[static_cast<std::size_t>(i)] != input[static_cast<std::size_t>(i)] * a + b) {
            failures[static_cast<std::size_t>(t)] = "thread " + std::to_string(t) + " round " +
                                                    std::to_string(round) + " element " + std::to_string(i);
            return;
          }
        }
      }
    } catch (const std::exception& e) {
      failures[static_cast<std::size_t>(t)] = e.what();
    }
  };
  std::thread t0(work, 0);
  std::thread t1(work, 1);
  t0.join();
  t1.join();
  EXPECT_EQ(failures[0], "");
  EXPECT_EQ(failures[1], "");
}

TEST_F(OpenCLBackend, WrapNativeHandles) {
  if (!hasEntry("image_ops/affine")) GTEST_SKIP() << "kernels/image_ops.cl is not embedded";
  cl_platform_id platform = nullptr;
  ASSERT_EQ(clGetPlatformIDs(1, &platform, nullptr), CL_SUCCESS);
  cl_device_id device = nullptr;
  ASSERT_EQ(clGetDeviceIDs(platform, CL_DEVICE_TYPE_ALL, 1, &device, nullptr), CL_SUCCESS);
  cl_int err = CL_SUCCESS;
  cl_context context = clCreateContext(nullptr, 1, &device, nullptr, nullptr, &err);
  ASSERT_EQ(err, CL_SUCCESS);
  cl_command_queue plain = clCreateCommandQueue(context, device, 0, &err);
  ASSERT_EQ(err, CL_SUCCESS);
  cl_command_queue profiled = clCreateCommandQueue(context, device, CL_QUEUE_PROFILING_ENABLE, &err);
  ASSERT_EQ(err, CL_SUCCESS);

  EXPECT_EQ(codeOf([&] { (void)opencl::wrap({context, device, plain}); }), ErrorCode::InvalidArgument);
  EXPECT_EQ(codeOf([&] { (void)opencl::wrap({context, device, nullptr}); }), ErrorCode::InvalidArgument);
  auto wrapped = opencl::wrap({context, device, profiled});
  // The caller may drop its references at once: the backend holds its own.
  clReleaseCommandQueue(profiled);
  clReleaseCommandQueue(plain);
  clReleaseContext(context);

  EXPECT_EQ(wrapped->kind(), BackendKind::OpenCL);
  const int n = 500;
  std::vector<float> input(n), out(n);
  for (int i = 0; i < n; ++i) input[static_cast<std::size_t>(i)] = static_cast<float>(i);
  Buffer src = wrapped->createBuffer(n * 4);
  Buffer dst = wrapped->createBuffer(n * 4);
  auto list = wrapped->createCommandList();
  list->upload(src, input.data(), n * 4);
  list->dispatch(affine(src, dst, n, 3.0f, 1.0f));
  list->download(dst, out.data(), n * 4);
  list->submit();
  list->wait();
  for (int i = 0; i < n; ++i)
    ASSERT_EQ(out[static_cast<std::size_t>(i)], 3.0f * static_cast<float>(i) + 1.0f);
  // A buffer of another backend is rejected.
  auto other = backend_->createCommandList();
  EXPECT_EQ(codeOf([&] { other->fill(src, 0); }), ErrorCode::InvalidArgument);
}

// Without an ICD (the loader pointed at an empty vendor directory, in a fresh
// process) enumerate() returns empty with a reason instead of throwing.
TEST(OpenCLEnumerate, NoIcdGivesEmptyListAndReason) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  const std::string dir = ::testing::TempDir() + "strand-no-opencl-vendors";
  EXPECT_EXIT(
      {
        std::filesystem::create_directories(dir);
        setenv("OCL_ICD_VENDORS", dir.c_str(), 1);
        setenv("OPENCL_VENDOR_PATH", dir.c_str(), 1);
        std::string why;
        const auto devices = opencl::enumerate(&why);
        std::cerr << "why: " << why << "\n";
        std::exit(devices.empty() && !why.empty() ? 0 : 1);
      },
      ::testing::ExitedWithCode(0), "why: .+");
}

}  // namespace
}  // namespace strand
