// Caller frames converted on the device, device buffers in and out of a
// Pipeline (through the Vulkan / OpenCL interop), on every backend: the
// results equal the host-upload path, and wrong buffers are clear errors.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include "strand/backend.hpp"
#include "strand/convert.hpp"
#include "strand/error.hpp"
#include "strand/image_view.hpp"
#include "strand/opencl_interop.hpp"
#include "strand/pipeline.hpp"
#include "strand/stages.hpp"
#include "strand/vulkan_interop.hpp"
#include "support/test_support.hpp"

namespace strand {
namespace {

constexpr int kW = 128, kH = 96;

// A stage that records nothing, so a pipeline can read back its converted
// input port "image" as it is.
class NoOpStage final : public Stage {
 public:
  std::string name() const override { return "noop"; }
  StageSpec setup() const override { return {{{"image", 1}}, {{"unused", 1}}}; }
  void validate(int, int) const override {}
  void compute(StageContext&) override {}
};

// Rows of `type` / `layout` with a padded stride: deterministic samples over
// the whole range, padding bytes set to a value that must never be read.
struct RawFrame {
  std::vector<std::uint32_t> words;  // 4-byte aligned storage
  ImageView view;
};

RawFrame makeRawFrame(int w, int h, PixelType type, PixelLayout layout, std::size_t padBytes) {
  RawFrame f;
  const std::size_t sample = bytesPerSample(type);
  const std::size_t row = static_cast<std::size_t>(w) * channelsOf(layout) * sample;
  const std::size_t stride = row + padBytes;
  f.words.assign((stride * h + 3) / 4, 0xA5A5A5A5u);
  auto* bytes = reinterpret_cast<unsigned char*>(f.words.data());
  std::uint32_t state = 12345u + static_cast<std::uint32_t>(type) * 7u + static_cast<std::uint32_t>(layout);
  for (int y = 0; y < h; ++y) {
    for (std::size_t i = 0; i < row / sample; ++i) {
      state = state * 1664525u + 1013904223u;
      unsigned char* at = bytes + y * stride + i * sample;
      if (type == PixelType::U8) {
        *at = static_cast<unsigned char>(state >> 24);
      } else if (type == PixelType::U16) {
        const auto v = static_cast<std::uint16_t>(state >> 16);
        std::memcpy(at, &v, 2);
      } else {
        const float v = static_cast<float>(state >> 8) / static_cast<float>(1 << 24) * 2.0f - 0.5f;
        std::memcpy(at, &v, 4);
      }
    }
  }
  f.view = ImageView{f.words.data(), w, h, type, layout, stride};
  return f;
}

Image download(Backend& backend, const Buffer& buffer, int w, int h, int channels) {
  Image out(w, h, channels);
  auto cmd = backend.createCommandList();
  cmd->download(buffer, out.data(), out.bytes());
  cmd->submit();
  cmd->wait();
  return out;
}

Buffer uploaded(Backend& backend, const void* data, std::size_t bytes) {
  Buffer b = backend.createBuffer(bytes);
  auto cmd = backend.createCommandList();
  cmd->upload(b, data, bytes);
  cmd->submit();
  cmd->wait();
  return b;
}

// The engine's own buffer, handed out and wrapped back through the native
// interop, as a caller's VkBuffer / cl_mem would be. `keep` holds the owner.
Buffer wrappedNative(Backend& backend, const Buffer& keep) {
  switch (backend.kind()) {
    case BackendKind::Vulkan:
      return vulkan::wrapBuffer(backend, vulkan::nativeBuffer(keep), keep.bytes());
    case BackendKind::OpenCL:
      return opencl::wrapBuffer(backend, opencl::nativeMem(keep));
    case BackendKind::Cpu:
      return keep;
  }
  return keep;
}

Image convertedOnDevice(Backend& backend, const ImageView& view) {
  PipelineOptions opt;
  opt.readback = {"image"};
  Pipeline p(backend, view.width, view.height, opt);
  p.add(std::make_unique<NoOpStage>());
  return p.wait(p.submit(view)).outputs.at("image");
}

Image vesselness(Pipeline& p, std::uint64_t id) {
  return p.wait(id).outputs.at("vesselness");
}

PipelineOptions frangiOptions() {
  PipelineOptions opt;
  opt.readback = {"vesselness"};
  return opt;
}

void expectEqual(const Image& a, const Image& b) {
  ASSERT_EQ(a.pixelCount(), b.pixelCount());
  ASSERT_EQ(a.channels(), b.channels());
  for (std::size_t i = 0; i < a.pixelCount() * a.channels(); ++i) ASSERT_EQ(a.data()[i], b.data()[i]) << i;
}

class DeviceFrames : public ::testing::TestWithParam<BackendKind> {
 protected:
  void SetUp() override {
    std::string why;
    backend_ = test::makeBackend(GetParam(), &why);
    if (!backend_) GTEST_SKIP() << why;
  }
  std::unique_ptr<Backend> backend_;
};

// Grey frames convert exactly (the same float operations everywhere); colour
// within 1e-6 of toGreyImage (the largest difference is printed). Odd width
// and a stride padded by 1..3 bytes: the last row's span is not whole words.
TEST_P(DeviceFrames, ConvertOnTheDeviceEqualsToGreyImage) {
  const int w = 37, h = 23;
  for (PixelType type : {PixelType::U8, PixelType::U16, PixelType::F32}) {
    for (PixelLayout layout :
         {PixelLayout::Grey, PixelLayout::BGR, PixelLayout::RGB, PixelLayout::BGRA, PixelLayout::RGBA}) {
      const std::size_t pad = bytesPerSample(type) * (type == PixelType::U8 ? 3 : 1);
      const RawFrame f = makeRawFrame(w, h, type, layout, pad);
      const Image host = toGreyImage(f.view);
      const Image device = convertedOnDevice(*backend_, f.view);
      const std::string what = std::string(toString(type)) + " " + toString(layout);
      if (layout == PixelLayout::Grey) {
        expectEqual(host, device);
      } else {
        const float diff = test::maxAbsDiff(host, device);
        EXPECT_LE(diff, 1e-6f) << what;
        std::printf("[convert] %s %s: max |device - toGreyImage| = %g\n", toString(backend_->kind()),
                    what.c_str(), static_cast<double>(diff));
      }
    }
  }
}

TEST_P(DeviceFrames, ViewsOfOtherFormatsShareOnePipeline) {
  // The convert stage follows the view's format from frame to frame.
  PipelineOptions opt;
  opt.readback = {"image"};
  Pipeline p(*backend_, kW, kH, opt);
  p.add(std::make_unique<NoOpStage>());
  const RawFrame a = makeRawFrame(kW, kH, PixelType::U8, PixelLayout::BGRA, 0);
  const RawFrame b = makeRawFrame(kW, kH, PixelType::U16, PixelLayout::Grey, 6);
  const std::uint64_t ia = p.submit(a.view);
  const std::uint64_t ib = p.submit(b.view);
  const FrameResult rb = p.wait(ib);
  const FrameResult ra = p.wait(ia);
  EXPECT_LE(test::maxAbsDiff(ra.outputs.at("image"), toGreyImage(a.view)), 1e-6f);
  expectEqual(rb.outputs.at("image"), toGreyImage(b.view));
  ASSERT_FALSE(ra.stageTimes.empty());
  EXPECT_EQ(ra.stageTimes.front().label, "convert");
}

TEST_P(DeviceFrames, NonFiniteFloatViewIsInvalidImage) {
  RawFrame f = makeRawFrame(kW, kH, PixelType::F32, PixelLayout::BGRA, 0);
  // The 4th sample is ignored, as in toGreyImage: a NaN there is accepted.
  reinterpret_cast<float*>(f.words.data())[3] = std::numeric_limits<float>::quiet_NaN();
  Pipeline p(*backend_, kW, kH, frangiOptions());
  p.add(makeFrangiStage({}));
  p.wait(p.submit(f.view));
  reinterpret_cast<float*>(f.words.data())[(5 * kW + 2) * 4 + 1] = std::numeric_limits<float>::infinity();
  EXPECT_NE(test::errorOf([&] { p.submit(f.view); }, ErrorCode::InvalidImage).find("pixel (2, 5)"),
            std::string::npos);
}

TEST_P(DeviceFrames, DeviceGreyFrameEqualsHostUpload) {
  const RawFrame f = makeRawFrame(kW, kH, PixelType::U8, PixelLayout::Grey, 0);
  const Image grey = toGreyImage(f.view);
  Pipeline host(*backend_, kW, kH, frangiOptions());
  host.add(makeFrangiStage({}));
  const Image expected = vesselness(host, host.submit(grey));

  const Buffer own = uploaded(*backend_, grey.data(), grey.bytes());
  const Buffer native = wrappedNative(*backend_, own);
  Pipeline dev(*backend_, kW, kH, frangiOptions());
  dev.add(makeFrangiStage({}));
  expectEqual(vesselness(dev, dev.submit(DeviceImage{native, kW, kH, 1})), expected);
  // The pipeline's own input buffer is back for a host frame after a lent one.
  expectEqual(vesselness(dev, dev.submit(grey)), expected);
}

TEST_P(DeviceFrames, DeviceRawFrameConvertsLikeTheHostView) {
  const RawFrame f = makeRawFrame(kW, kH, PixelType::U8, PixelLayout::BGRA, 8);
  Pipeline host(*backend_, kW, kH, frangiOptions());
  host.add(makeFrangiStage({}));
  const Image expected = vesselness(host, host.submit(f.view));

  const std::size_t bytes = convertParamsOf(f.view).rawBytes(kW, kH);
  const Buffer own = uploaded(*backend_, f.words.data(), bytes);
  const Buffer native = wrappedNative(*backend_, own);
  Pipeline dev(*backend_, kW, kH, frangiOptions());
  dev.add(makeFrangiStage({}));
  DeviceFrameView v{native, kW, kH, PixelType::U8, PixelLayout::BGRA, f.view.strideBytes};
  expectEqual(vesselness(dev, dev.submit(v)), expected);
}

TEST_P(DeviceFrames, DeviceOutputsEqualReadbackAndStayValidWhileHeld) {
  PipelineOptions opt = frangiOptions();
  opt.deviceOutputs = {"vesselness"};
  opt.framesInFlight = 2;
  Pipeline p(*backend_, kW, kH, opt);
  p.add(makeFrangiStage({}));
  const RawFrame first = makeRawFrame(kW, kH, PixelType::U8, PixelLayout::Grey, 0);
  FrameResult r0 = p.wait(p.submit(first.view));
  const DeviceImage held = r0.deviceOutputs.at("vesselness");
  EXPECT_EQ(held.width, kW);
  EXPECT_EQ(held.channels, 1);
  expectEqual(download(*backend_, held.buffer, kW, kH, 1), r0.outputs.at("vesselness"));
  r0 = {};  // `held` is now the only copy outside the pipeline

  // More frames than slots, of other content: none may write `held`.
  std::vector<const void*> seen;
  for (int i = 0; i < 5; ++i) {
    const RawFrame other = makeRawFrame(kW, kH, PixelType::U16, PixelLayout::Grey, 2 * i);
    FrameResult r = p.wait(p.submit(other.view));
    const Buffer& out = r.deviceOutputs.at("vesselness").buffer;
    EXPECT_NE(out.impl(), held.buffer.impl());
    seen.push_back(out.impl());
    expectEqual(download(*backend_, out, kW, kH, 1), r.outputs.at("vesselness"));
  }
  Pipeline ref(*backend_, kW, kH, frangiOptions());
  ref.add(makeFrangiStage({}));
  expectEqual(download(*backend_, held.buffer, kW, kH, 1), vesselness(ref, ref.submit(first.view)));
  // Released buffers are recycled: 5 frames on 2 slots used at most 2 + 1 buffers.
  std::sort(seen.begin(), seen.end());
  EXPECT_LE(std::unique(seen.begin(), seen.end()) - seen.begin(), 3);
}

TEST_P(DeviceFrames, WrongBuffersAreClearErrors) {
  Pipeline p(*backend_, kW, kH, frangiOptions());
  p.add(makeFrangiStage({}));
  const Buffer small = backend_->createBuffer(kW * kH * 4 - 4);
  EXPECT_NE(test::errorOf(
                [&] {
                  p.submit(DeviceImage{small, kW, kH, 1});
                },
                ErrorCode::InvalidArgument)
                .find("the frame needs"),
            std::string::npos);
  EXPECT_NE(test::errorOf(
                [&] {
                  p.submit(DeviceFrameView{small, kW, kH, PixelType::F32, PixelLayout::Grey, 0});
                },
                ErrorCode::InvalidArgument)
                .find("the frame needs"),
            std::string::npos);
  EXPECT_NE(test::errorOf(
                [&] {
                  p.submit(DeviceImage{Buffer(), kW, kH, 1});
                },
                ErrorCode::InvalidArgument)
                .find("empty"),
            std::string::npos);
  const Buffer whole = backend_->createBuffer(kW * kH * 4);
  EXPECT_NE(test::errorOf(
                [&] {
                  p.submit(DeviceImage{whole, kW, kH - 1, 1});
                },
                ErrorCode::InvalidImage)
                .find("pipeline expects 128x96"),
            std::string::npos);
  // A buffer of another backend (another device of the same API too).
  for (BackendKind other : test::availableBackends()) {
    std::string why;
    auto foreign = test::makeBackend(other, &why);
    if (!foreign || (other == BackendKind::Cpu && GetParam() == BackendKind::Cpu)) continue;
    const Buffer b = foreign->createBuffer(kW * kH * 4);
    EXPECT_NE(test::errorOf(
                  [&] {
                    p.submit(DeviceImage{b, kW, kH, 1});
                  },
                  ErrorCode::InvalidArgument)
                  .find("another backend"),
              std::string::npos)
        << toString(other);
  }
  // The interop refuses buffers and backends of another API.
  std::string why;
  auto cpu = test::makeBackend(BackendKind::Cpu, &why);
  const Buffer cpuBuffer = cpu->createBuffer(16);
  EXPECT_NE(
      test::errorOf([&] { vulkan::nativeBuffer(cpuBuffer); }, ErrorCode::InvalidArgument).find("Vulkan"),
      std::string::npos);
  EXPECT_NE(test::errorOf([&] { opencl::nativeMem(cpuBuffer); }, ErrorCode::InvalidArgument).find("OpenCL"),
            std::string::npos);
  EXPECT_NE(test::errorOf([&] { vulkan::wrapBuffer(*cpu, VK_NULL_HANDLE, 16); }, ErrorCode::InvalidArgument)
                .find("not vulkan"),
            std::string::npos);
  EXPECT_NE(test::errorOf([&] { opencl::wrapBuffer(*cpu, nullptr); }, ErrorCode::InvalidArgument)
                .find("not opencl"),
            std::string::npos);
  if (GetParam() == BackendKind::Vulkan) {
    EXPECT_NE(
        test::errorOf([&] { vulkan::wrapBuffer(*backend_, VK_NULL_HANDLE, 16); }, ErrorCode::InvalidArgument)
            .find("null"),
        std::string::npos);
  }
  if (GetParam() == BackendKind::OpenCL) {
    EXPECT_NE(test::errorOf([&] { opencl::wrapBuffer(*backend_, nullptr); }, ErrorCode::InvalidArgument)
                  .find("null"),
              std::string::npos);
  }
  // Device outputs must name an output port.
  PipelineOptions bad = frangiOptions();
  bad.deviceOutputs = {"image"};
  Pipeline q(*backend_, kW, kH, bad);
  q.add(makeFrangiStage({}));
  EXPECT_NE(test::errorOf(
                [&] {
                  q.submit(DeviceImage{whole, kW, kH, 1});
                },
                ErrorCode::InvalidArgument)
                .find("is a pipeline input"),
            std::string::npos);
}

std::string backendName(const ::testing::TestParamInfo<BackendKind>& info) {
  return toString(info.param);
}

INSTANTIATE_TEST_SUITE_P(AllBackends, DeviceFrames,
                         ::testing::Values(BackendKind::Cpu, BackendKind::Vulkan, BackendKind::OpenCL),
                         backendName);

}  // namespace
}  // namespace strand
