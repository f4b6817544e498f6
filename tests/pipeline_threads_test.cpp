// The threading model (docs/embedding.md, "Threading"): several Pipelines,
// each used by one thread, share one Backend. Three threads with three
// pipelines each (host images, 8-bit BGRx views and 16-bit views converted
// on the device) give results bit-identical to the same work run serially.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <exception>
#include <string>
#include <thread>
#include <vector>

#include "strand/backend.hpp"
#include "strand/image_view.hpp"
#include "strand/pipeline.hpp"
#include "strand/stages.hpp"
#include "support/test_support.hpp"

namespace strand {
namespace {

constexpr int kW = 128, kH = 96, kThreads = 3, kFrames = 8;

// A grey frame with a bright curve that moves with (thread, frame).
Image frameOf(int thread, int frame) {
  Image img(kW, kH, 1);
  const float phase = 0.7f * static_cast<float>(thread) + 0.31f * static_cast<float>(frame);
  for (int y = 0; y < kH; ++y) {
    for (int x = 0; x < kW; ++x) {
      const float cy = 48.0f + 20.0f * std::sin(0.06f * static_cast<float>(x) + phase);
      const float d = (static_cast<float>(y) - cy) / 2.5f;
      img.row(y)[x] = 0.2f + 0.6f * std::exp(-d * d) + 0.05f * std::sin(0.3f * static_cast<float>(x + y));
    }
  }
  return img;
}

std::vector<std::uint8_t> bgrxOf(const Image& img) {
  std::vector<std::uint8_t> px(static_cast<std::size_t>(kW) * kH * 4);
  for (std::size_t i = 0; i < img.pixelCount(); ++i) {
    const auto v = static_cast<std::uint8_t>(std::lround(std::fmin(1.0f, img.data()[i]) * 255.0f));
    px[4 * i] = v;
    px[4 * i + 1] = static_cast<std::uint8_t>(255 - v);
    px[4 * i + 2] = v;
    px[4 * i + 3] = 0;
  }
  return px;
}

std::vector<std::uint16_t> u16Of(const Image& img) {
  std::vector<std::uint16_t> px(img.pixelCount());
  for (std::size_t i = 0; i < px.size(); ++i)
    px[i] = static_cast<std::uint16_t>(std::lround(std::fmin(1.0f, img.data()[i]) * 65535.0f));
  return px;
}

// Every output of one thread's work: [pipeline][frame] -> images in port order.
using Outputs = std::vector<std::vector<std::vector<Image>>>;

// One thread's work: three pipelines on `backend`, 8 frames each, two in
// flight per pipeline, submissions interleaved across the three.
Outputs runThread(Backend& backend, int thread) {
  std::vector<std::unique_ptr<Pipeline>> p;
  PipelineOptions a;
  a.readback = {"vesselness", "blurred_direction"};
  p.push_back(std::make_unique<Pipeline>(backend, kW, kH, a));
  p[0]->add(makeFrangiStage({})).add(makeDirectionalBlurStage({}));
  PipelineOptions b;
  b.readback = {"vesselness"};
  p.push_back(std::make_unique<Pipeline>(backend, kW, kH, b));
  p[1]->add(makeFrangiStage({}));
  FrangiParams dark;
  dark.sigmas = {1.5f, 3.0f};
  dark.polarity = Polarity::Dark;
  p.push_back(std::make_unique<Pipeline>(backend, kW, kH, b));
  p[2]->add(makeFrangiStage(dark));

  Outputs out(3, std::vector<std::vector<Image>>(kFrames));
  std::vector<std::uint64_t> pending(3);
  auto collect = [&](int k, int f) {
    FrameResult r = p[k]->wait(pending[k]);
    for (const auto& [name, img] : r.outputs) out[k][f].push_back(img);
  };
  for (int f = 0; f < kFrames; ++f) {
    const Image grey = frameOf(thread, f);
    const std::vector<std::uint8_t> bgrx = bgrxOf(grey);
    const std::vector<std::uint16_t> u16 = u16Of(grey);
    std::vector<std::uint64_t> ids{
        p[0]->submit(grey), p[1]->submit(ImageView{bgrx.data(), kW, kH, PixelType::U8, PixelLayout::BGRA, 0}),
        p[2]->submit(ImageView{u16.data(), kW, kH, PixelType::U16, PixelLayout::Grey, 0})};
    for (int k = 0; k < 3; ++k) {
      if (f > 0) collect(k, f - 1);
      pending[k] = ids[k];
    }
  }
  for (int k = 0; k < 3; ++k) collect(k, kFrames - 1);
  return out;
}

class PipelineThreads : public ::testing::TestWithParam<BackendKind> {};

TEST_P(PipelineThreads, PipelinesOnSeveralThreadsSharingOneBackendMatchSerialRuns) {
  std::string why;
  auto backend = test::makeBackend(GetParam(), &why);
  if (!backend) GTEST_SKIP() << why;
  std::vector<Outputs> serial;
  for (int t = 0; t < kThreads; ++t) serial.push_back(runThread(*backend, t));

  std::vector<Outputs> parallel(kThreads);
  std::vector<std::exception_ptr> errors(kThreads);
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t) {
    threads.emplace_back([&, t] {
      try {
        parallel[t] = runThread(*backend, t);
      } catch (...) {
        errors[t] = std::current_exception();
      }
    });
  }
  for (auto& th : threads) th.join();
  for (auto& e : errors)
    if (e) std::rethrow_exception(e);

  for (int t = 0; t < kThreads; ++t) {
    for (int k = 0; k < 3; ++k) {
      for (int f = 0; f < kFrames; ++f) {
        const auto& s = serial[t][k][f];
        const auto& q = parallel[t][k][f];
        ASSERT_EQ(s.size(), q.size());
        ASSERT_FALSE(s.empty());
        for (std::size_t o = 0; o < s.size(); ++o) {
          ASSERT_EQ(s[o].bytes(), q[o].bytes());
          ASSERT_GT(test::maxAbs(s[o]), 0.0f) << "thread " << t << " pipeline " << k << " frame " << f;
          ASSERT_EQ(std::memcmp(s[o].data(), q[o].data(), s[o].bytes()), 0)
              << "thread " << t << " pipeline " << k << " frame " << f << " output " << o;
        }
      }
    }
  }
}

std::string backendName(const ::testing::TestParamInfo<BackendKind>& info) {
  return toString(info.param);
}

INSTANTIATE_TEST_SUITE_P(AllBackends, PipelineThreads,
                         ::testing::Values(BackendKind::Cpu, BackendKind::Vulkan, BackendKind::OpenCL),
                         backendName);

}  // namespace
}  // namespace strand
