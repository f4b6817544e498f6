// The Vulkan backend on whatever Vulkan driver is installed (lavapipe in CI).
// Tests skip only when vulkan::enumerate() finds no device, printing why.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <memory>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "strand/backend.hpp"
#include "strand/error.hpp"
#include "strand/vulkan_interop.hpp"

namespace strand {
namespace {

class VulkanBackendTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string why;
    devices_ = vulkan::enumerate(&why);
    if (devices_.empty()) GTEST_SKIP() << "no Vulkan device: " << why;
    backend_ = vulkan::create(devices_.front().index);
  }

  std::vector<float> randomFloats(std::size_t n, std::uint32_t seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> dist(-1.0e6f, 1.0e6f);
    std::vector<float> v(n);
    for (float& x : v) x = dist(rng);
    return v;
  }

  // dst = src * a + b through image_ops/affine.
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

  std::vector<DeviceInfo> devices_;
  std::unique_ptr<Backend> backend_;
};

TEST_F(VulkanBackendTest, EnumerateReportsDevice) {
  const DeviceInfo& d = devices_.front();
  EXPECT_EQ(d.backend, BackendKind::Vulkan);
  EXPECT_FALSE(d.name.empty());
  EXPECT_GT(d.subgroupSize, 0u);
  EXPECT_EQ(d.api.rfind("Vulkan 1.", 0), 0u) << d.api;
  EXPECT_FALSE(d.driver.empty());
  EXPECT_GT(d.maxWorkgroupInvocations, 0u);
  EXPECT_GT(d.sharedMemoryBytes, 0u);
  EXPECT_GT(d.globalMemoryBytes, 0u);
  const DeviceInfo& created = backend_->info();
  EXPECT_EQ(created.name, d.name);
  EXPECT_EQ(created.index, d.index);
  EXPECT_EQ(backend_->kind(), BackendKind::Vulkan);
  std::printf("vulkan device #%d: %s | %s | %s | subgroup %u | fp16 %d fp64 %d floatAtomics %d\n", d.index,
              d.name.c_str(), d.driver.c_str(), d.api.c_str(), d.subgroupSize, d.fp16, d.fp64,
              d.floatAtomics);
}

TEST_F(VulkanBackendTest, CreateBadIndexThrowsBackendUnavailable) {
  try {
    vulkan::create(9999);
    FAIL() << "create(9999) did not throw";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::BackendUnavailable) << e.what();
  }
}

TEST_F(VulkanBackendTest, ZeroSizeBufferThrows) {
  try {
    backend_->createBuffer(0);
    FAIL() << "createBuffer(0) did not throw";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::InvalidArgument) << e.what();
  }
}

TEST_F(VulkanBackendTest, UploadDownloadRoundTripIsExact) {
  const std::vector<float> input = randomFloats(100003, 1);
  const std::size_t bytes = input.size() * sizeof(float);
  Buffer buffer = backend_->createBuffer(bytes);
  EXPECT_EQ(buffer.bytes(), bytes);
  std::vector<float> output(input.size(), 0.0f);
  auto list = backend_->createCommandList();
  list->upload(buffer, input.data(), bytes);
  list->download(buffer, output.data(), bytes);
  list->submit();
  list->wait();
  list->wait();  // a second wait is a no-op
  EXPECT_TRUE(list->ready());
  EXPECT_EQ(std::memcmp(input.data(), output.data(), bytes), 0);
}

TEST_F(VulkanBackendTest, UploadCopiesSourceImmediately) {
  std::vector<std::uint32_t> data(256, 7u);
  Buffer buffer = backend_->createBuffer(data.size() * 4);
  std::vector<std::uint32_t> out(data.size(), 0u);
  auto list = backend_->createCommandList();
  list->upload(buffer, data.data(), data.size() * 4);
  std::fill(data.begin(), data.end(), 9u);  // the caller may reuse src at once
  list->download(buffer, out.data(), out.size() * 4);
  list->submit();
  list->wait();
  EXPECT_TRUE(std::all_of(out.begin(), out.end(), [](std::uint32_t v) { return v == 7u; }));
}

TEST_F(VulkanBackendTest, FillThenDownloadGivesPattern) {
  const std::size_t words = 4099;
  Buffer buffer = backend_->createBuffer(words * 4);
  std::vector<std::uint32_t> out(words, 0u);
  auto list = backend_->createCommandList();
  list->fill(buffer, 0xdeadbeefu);
  list->download(buffer, out.data(), words * 4);
  list->submit();
  list->wait();
  EXPECT_TRUE(std::all_of(out.begin(), out.end(), [](std::uint32_t v) { return v == 0xdeadbeefu; }));

  // Upload after fill, in the same list: the later transfer wins.
  list->reset();
  std::vector<std::uint32_t> ones(words, 1u);
  list->fill(buffer, 5u);
  list->upload(buffer, ones.data(), 8);  // first two words only
  list->download(buffer, out.data(), words * 4);
  list->submit();
  list->wait();
  EXPECT_EQ(out[0], 1u);
  EXPECT_EQ(out[1], 1u);
  EXPECT_EQ(out[2], 5u);
  EXPECT_EQ(out[words - 1], 5u);
}

TEST_F(VulkanBackendTest, DispatchAffine) {
  const int n = 10000;  // not a multiple of the local size
  const std::vector<float> input = randomFloats(n, 2);
  Buffer src = backend_->createBuffer(n * sizeof(float));
  Buffer dst = backend_->createBuffer(n * sizeof(float));
  backend_->compile("image_ops", "affine", {64, 1});
  std::vector<float> output(n, 0.0f);
  auto list = backend_->createCommandList();
  list->upload(src, input.data(), n * sizeof(float));
  list->dispatch(affine(src, dst, n, 0.5f, -3.0f));
  list->download(dst, output.data(), n * sizeof(float));
  list->submit();
  list->wait();
  for (int i = 0; i < n; ++i) {
    ASSERT_FLOAT_EQ(output[i], input[i] * 0.5f - 3.0f) << "at " << i;
  }
}

TEST_F(VulkanBackendTest, DependentDispatchesWithBarrier) {
  const int n = 4096;
  std::vector<float> input(n);
  for (int i = 0; i < n; ++i) input[i] = static_cast<float>(i);
  Buffer a = backend_->createBuffer(n * sizeof(float));
  Buffer b = backend_->createBuffer(n * sizeof(float));
  std::vector<float> output(n, 0.0f);
  auto list = backend_->createCommandList();
  list->upload(a, input.data(), n * sizeof(float));
  list->dispatch(affine(a, b, n, 2.0f, 1.0f));  // b = 2i + 1
  list->barrier();
  list->dispatch(affine(b, a, n, 3.0f, 0.0f));  // a = 6i + 3
  list->download(a, output.data(), n * sizeof(float));
  list->submit();
  list->wait();
  for (int i = 0; i < n; ++i) ASSERT_EQ(output[i], 6.0f * i + 3.0f) << "at " << i;
}

TEST_F(VulkanBackendTest, TwoCommandListsInFlight) {
  const int n = 50000;
  const std::vector<float> input = randomFloats(n, 3);
  const std::size_t bytes = n * sizeof(float);
  Buffer src1 = backend_->createBuffer(bytes), dst1 = backend_->createBuffer(bytes);
  Buffer src2 = backend_->createBuffer(bytes), dst2 = backend_->createBuffer(bytes);
  std::vector<float> out1(n), out2(n);
  auto list1 = backend_->createCommandList();
  auto list2 = backend_->createCommandList();
  for (int frame = 0; frame < 3; ++frame) {
    const float gain = static_cast<float>(frame + 1);
    list1->upload(src1, input.data(), bytes);
    list1->dispatch(affine(src1, dst1, n, gain, 1.0f));
    list1->download(dst1, out1.data(), bytes);
    list2->upload(src2, input.data(), bytes);
    list2->dispatch(affine(src2, dst2, n, -gain, 2.0f));
    list2->download(dst2, out2.data(), bytes);
    list1->submit();
    list2->submit();  // both in flight
    list2->wait();
    list1->wait();
    for (int i = 0; i < n; ++i) {
      ASSERT_FLOAT_EQ(out1[i], input[i] * gain + 1.0f) << "frame " << frame << " at " << i;
      ASSERT_FLOAT_EQ(out2[i], input[i] * -gain + 2.0f) << "frame " << frame << " at " << i;
    }
    list1->reset();
    list2->reset();
  }
}

// Threads record and submit their own lists on one backend: the pipeline
// cache and the queue are shared under their mutexes.
TEST_F(VulkanBackendTest, ListsOnSeveralThreads) {
  const int n = 20000;
  const int threads = 4;
  std::vector<std::vector<float>> outputs(threads, std::vector<float>(n, 0.0f));
  std::vector<std::thread> workers;
  for (int t = 0; t < threads; ++t) {
    workers.emplace_back([&, t] {
      std::vector<float> input(n, static_cast<float>(t));
      Buffer src = backend_->createBuffer(n * sizeof(float));
      Buffer dst = backend_->createBuffer(n * sizeof(float));
      auto list = backend_->createCommandList();
      for (int frame = 0; frame < 4; ++frame) {
        list->upload(src, input.data(), n * sizeof(float));
        Dispatch d = affine(src, dst, n, 2.0f, static_cast<float>(frame));
        d.local = {static_cast<std::uint32_t>(32 << (t % 2)), 1};  // two pipelines, built concurrently
        list->dispatch(d);
        list->download(dst, outputs[t].data(), n * sizeof(float));
        list->submit();
        list->wait();
        list->reset();
      }
    });
  }
  for (std::thread& w : workers) w.join();
  for (int t = 0; t < threads; ++t) {
    EXPECT_EQ(outputs[t][0], 2.0f * t + 3.0f) << "thread " << t;
    EXPECT_EQ(outputs[t][n - 1], 2.0f * t + 3.0f) << "thread " << t;
  }
}

TEST_F(VulkanBackendTest, ReadyEventuallyTrue) {
  Buffer buffer = backend_->createBuffer(1024);
  auto list = backend_->createCommandList();
  list->fill(buffer, 1u);
  list->submit();
  while (!list->ready()) {
  }
  list->wait();
  EXPECT_TRUE(list->ready());
}

TEST_F(VulkanBackendTest, UnknownProgramThrows) {
  Buffer buffer = backend_->createBuffer(64);
  auto list = backend_->createCommandList();
  Dispatch d;
  d.program = "no_such_program";
  d.entry = "main";
  d.buffers = {buffer};
  EXPECT_THROW(list->dispatch(d), Error);
  EXPECT_THROW(backend_->compile("no_such_program", "main", {16, 16}), Error);
  // The list stays usable after the failed dispatch.
  list->fill(buffer, 3u);
  list->submit();
  list->wait();
}

TEST_F(VulkanBackendTest, InvalidDispatchesThrowInvalidArgument) {
  Buffer src = backend_->createBuffer(256), dst = backend_->createBuffer(256);
  auto list = backend_->createCommandList();
  auto expectInvalid = [&](const Dispatch& d, const char* what) {
    try {
      list->dispatch(d);
      ADD_FAILURE() << what << ": no throw";
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), ErrorCode::InvalidArgument) << what << ": " << e.what();
    }
  };
  Dispatch tooBig = affine(src, dst, 64, 1.0f, 0.0f);
  tooBig.local = {backend_->info().maxWorkgroupInvocations, 2};
  expectInvalid(tooBig, "local size over maxWorkgroupInvocations");
  Dispatch manyScalars = affine(src, dst, 64, 1.0f, 0.0f);
  manyScalars.scalars.resize(1024);
  expectInvalid(manyScalars, "push constants over the limit");
  Dispatch fewBuffers = affine(src, dst, 64, 1.0f, 0.0f);
  fewBuffers.buffers.pop_back();
  expectInvalid(fewBuffers, "fewer buffers than the shader binds");
  Dispatch fewScalars = affine(src, dst, 64, 1.0f, 0.0f);
  fewScalars.scalars.pop_back();
  expectInvalid(fewScalars, "fewer scalars than the shader reads");
  Dispatch emptyBuffer = affine(src, Buffer(), 64, 1.0f, 0.0f);
  expectInvalid(emptyBuffer, "empty buffer");
}

TEST_F(VulkanBackendTest, MisuseThrowsInternal) {
  Buffer buffer = backend_->createBuffer(64);
  auto list = backend_->createCommandList();
  auto expectInternal = [](auto&& f, const char* what) {
    try {
      f();
      ADD_FAILURE() << what << ": no throw";
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), ErrorCode::Internal) << what << ": " << e.what();
    }
  };
  expectInternal([&] { list->hostTask([] {}); }, "hostTask");
  expectInternal([&] { list->wait(); }, "wait before submit");
  list->fill(buffer, 0u);
  list->submit();
  expectInternal([&] { list->fill(buffer, 1u); }, "record after submit");
  expectInternal([&] { list->submit(); }, "submit twice");
  list->wait();
  expectInternal([&] { list->upload(buffer, &buffer, 4); }, "record after wait");
  list->reset();
  list->fill(buffer, 1u);  // re-armed
  list->submit();
  list->wait();
}

TEST_F(VulkanBackendTest, TimingsOnePerScope) {
  const int n = 65536;
  Buffer a = backend_->createBuffer(n * sizeof(float));
  Buffer b = backend_->createBuffer(n * sizeof(float));
  auto list = backend_->createCommandList();
  // More scopes than one query pool holds, to exercise growth.
  const int scopes = 40;
  list->fill(a, 0u);
  for (int i = 0; i < scopes; ++i) {
    list->beginTimer("scope" + std::to_string(i));
    list->dispatch(affine(a, b, n, 1.0f, 1.0f));
    list->barrier();
    list->endTimer();
  }
  list->submit();
  list->wait();
  const std::vector<Timing> t = list->timings();
  ASSERT_EQ(t.size(), static_cast<std::size_t>(scopes));
  for (int i = 0; i < scopes; ++i) {
    EXPECT_EQ(t[i].label, "scope" + std::to_string(i));
    EXPECT_GE(t[i].ms, 0.0);
  }
  // Re-armed lists start with no timings; nested scopes keep record order.
  list->reset();
  EXPECT_TRUE(list->timings().empty());
  list->beginTimer("outer");
  list->beginTimer("inner");
  list->dispatch(affine(a, b, n, 1.0f, 1.0f));
  list->endTimer();
  list->endTimer();
  list->submit();
  list->wait();
  const std::vector<Timing> nested = list->timings();
  ASSERT_EQ(nested.size(), 2u);
  EXPECT_EQ(nested[0].label, "outer");
  EXPECT_EQ(nested[1].label, "inner");
  EXPECT_GE(nested[0].ms, nested[1].ms);
}

TEST_F(VulkanBackendTest, ProgramEntriesListsEmbeddedPrograms) {
  const std::vector<std::string> entries = backend_->programEntries();
  EXPECT_NE(std::find(entries.begin(), entries.end(), "image_ops/affine"), entries.end());
  // Every embedded entry builds on this device.
  for (const std::string& e : entries) {
    const std::size_t slash = e.find('/');
    ASSERT_NE(slash, std::string::npos) << e;
    EXPECT_NO_THROW(backend_->compile(e.substr(0, slash), e.substr(slash + 1), {16, 16})) << e;
  }
}

// wrap(): the application owns instance, device and queue; the backend uses
// them and destroys only its own objects.
TEST_F(VulkanBackendTest, WrapUsesCallerHandles) {
  VkApplicationInfo app{};
  app.sType = VK_STRUCTURE_TYPE_APPLICATION_INFO;
  app.apiVersion = VK_API_VERSION_1_1;
  VkInstanceCreateInfo instanceInfo{};
  instanceInfo.sType = VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO;
  instanceInfo.pApplicationInfo = &app;
  VkInstance instance = VK_NULL_HANDLE;
  ASSERT_EQ(vkCreateInstance(&instanceInfo, nullptr, &instance), VK_SUCCESS);
  std::uint32_t count = 0;
  vkEnumeratePhysicalDevices(instance, &count, nullptr);
  std::vector<VkPhysicalDevice> physical(count);
  vkEnumeratePhysicalDevices(instance, &count, physical.data());
  VkPhysicalDevice pd = physical[static_cast<std::size_t>(devices_.front().index)];
  std::uint32_t familyCount = 0;
  vkGetPhysicalDeviceQueueFamilyProperties(pd, &familyCount, nullptr);
  std::vector<VkQueueFamilyProperties> families(familyCount);
  vkGetPhysicalDeviceQueueFamilyProperties(pd, &familyCount, families.data());
  std::uint32_t family = 0;
  while (family < familyCount && (families[family].queueFlags & VK_QUEUE_COMPUTE_BIT) == 0) ++family;
  ASSERT_LT(family, familyCount);
  const float priority = 1.0f;
  VkDeviceQueueCreateInfo queueInfo{};
  queueInfo.sType = VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO;
  queueInfo.queueFamilyIndex = family;
  queueInfo.queueCount = 1;
  queueInfo.pQueuePriorities = &priority;
  VkDeviceCreateInfo deviceInfo{};
  deviceInfo.sType = VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO;
  deviceInfo.queueCreateInfoCount = 1;
  deviceInfo.pQueueCreateInfos = &queueInfo;
  VkDevice device = VK_NULL_HANDLE;
  ASSERT_EQ(vkCreateDevice(pd, &deviceInfo, nullptr, &device), VK_SUCCESS);
  VkQueue queue = VK_NULL_HANDLE;
  vkGetDeviceQueue(device, family, 0, &queue);

  {
    vulkan::NativeHandles handles{instance, pd, device, queue, family};
    auto wrapped = vulkan::wrap(handles);
    EXPECT_EQ(wrapped->info().name, devices_.front().name);
    EXPECT_EQ(wrapped->info().index, devices_.front().index);
    const int n = 1000;
    std::vector<float> input(n, 2.0f), output(n, 0.0f);
    Buffer src = wrapped->createBuffer(n * sizeof(float));
    Buffer dst = wrapped->createBuffer(n * sizeof(float));
    auto list = wrapped->createCommandList();
    list->upload(src, input.data(), n * sizeof(float));
    list->dispatch(affine(src, dst, n, 4.0f, 1.0f));
    list->download(dst, output.data(), n * sizeof(float));
    list->submit();
    list->wait();
    EXPECT_EQ(output[n - 1], 9.0f);

    vulkan::NativeHandles badFamily = handles;
    badFamily.queueFamilyIndex = familyCount;
    EXPECT_THROW(vulkan::wrap(badFamily), Error);
  }
  // The caller's handles are still alive and usable after the backend is gone.
  EXPECT_EQ(vkQueueWaitIdle(queue), VK_SUCCESS);
  EXPECT_EQ(vkDeviceWaitIdle(device), VK_SUCCESS);
  vkDestroyDevice(device, nullptr);
  vkDestroyInstance(instance, nullptr);
}

TEST_F(VulkanBackendTest, BuffersOutliveBackend) {
  Buffer buffer = backend_->createBuffer(64);
  auto list = backend_->createCommandList();
  backend_.reset();  // buffers and lists keep the device alive
  std::vector<std::uint32_t> out(16, 0u);
  list->fill(buffer, 42u);
  list->download(buffer, out.data(), 64);
  list->submit();
  list->wait();
  EXPECT_EQ(out[15], 42u);
}

}  // namespace
}  // namespace strand
