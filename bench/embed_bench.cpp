// strand_embed_bench: what the way a frame enters a Pipeline costs. The same
// 640x480 frames go through one Frangi pipeline (sigma 2, "vesselness" read
// back, two frames in flight) as a float Image, as an 8-bit grey ImageView,
// as an 8-bit BGRx ImageView (both converted on the device), as that BGRx
// view converted on the host by toGreyImage() and submitted as an Image (the
// path submit(ImageView) took before the convert stage), as a float grey
// frame already in a device Buffer, and as BGRx rows already in a device
// Buffer. Prints JSON per backend and mode: frames/s over the timed frames,
// the median / p90 submit-to-result latency and the convert stage's device
// time, each the median over --rounds rounds that alternate the modes. Engine-only, like strand_gpu_bench.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "strand/device.hpp"
#include "strand/error.hpp"
#include "strand/frangi.hpp"
#include "strand/image_view.hpp"
#include "strand/pipeline.hpp"

namespace {

using Json = nlohmann::ordered_json;
using Clock = std::chrono::steady_clock;

// A grey frame with a few bright curves, different for each index.
strand::Image frameOf(int w, int h, int index) {
  strand::Image img(w, h, 1);
  const float phase = 0.37f * static_cast<float>(index);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      float v = 0.15f + 0.03f * std::sin(0.2f * static_cast<float>(x + 2 * y));
      for (int k = 0; k < 3; ++k) {
        const float cy = static_cast<float>(h) * (0.25f + 0.25f * static_cast<float>(k)) +
                         25.0f * std::sin(0.02f * static_cast<float>(x) + phase + static_cast<float>(k));
        const float d = (static_cast<float>(y) - cy) / 3.0f;
        v += 0.6f * std::exp(-d * d);
      }
      img.row(y)[x] = std::fmin(v, 1.0f);
    }
  }
  return img;
}

struct Frame {
  strand::Image grey;              // as float, and what the views hold
  std::vector<std::uint8_t> u8;    // grey, 1 byte per pixel
  std::vector<std::uint8_t> bgrx;  // 4 bytes per pixel, x = 0
};

Frame makeFrame(int w, int h, int index) {
  Frame f;
  f.grey = frameOf(w, h, index);
  f.u8.resize(f.grey.pixelCount());
  f.bgrx.resize(4 * f.grey.pixelCount());
  for (std::size_t i = 0; i < f.u8.size(); ++i) {
    const auto v = static_cast<std::uint8_t>(std::lround(f.grey.data()[i] * 255.0f));
    f.u8[i] = v;
    f.bgrx[4 * i] = f.bgrx[4 * i + 1] = f.bgrx[4 * i + 2] = v;
    f.bgrx[4 * i + 3] = 0;
  }
  return f;
}

strand::Buffer uploaded(strand::Backend& backend, const void* data, std::size_t bytes) {
  strand::Buffer b = backend.createBuffer(bytes);
  auto cmd = backend.createCommandList();
  cmd->upload(b, data, bytes);
  cmd->submit();
  cmd->wait();
  return b;
}

// Device copies of the frames, uploaded before the timing starts (the
// caller's frames are already on the device in that mode).
struct DeviceFrames {
  std::vector<strand::Buffer> grey, bgrx;
};

Json runMode(strand::Backend& backend, const std::string& mode, const std::vector<Frame>& frames,
             const DeviceFrames& device, int w, int h, int count, int warmup) {
  strand::PipelineOptions opt;
  opt.readback = {"vesselness"};
  opt.framesInFlight = 2;
  opt.warmupFrames = warmup;
  strand::Pipeline p(backend, w, h, opt);
  strand::FrangiParams fp;
  fp.sigmas = {2.0f};
  p.add(strand::makeFrangiStage(fp));
  auto submit = [&](int i) {
    const std::size_t k = static_cast<std::size_t>(i) % frames.size();
    const Frame& f = frames[k];
    if (mode == "image") return p.submit(f.grey);
    if (mode == "view_u8_grey")
      return p.submit(
          strand::ImageView{f.u8.data(), w, h, strand::PixelType::U8, strand::PixelLayout::Grey, 0});
    if (mode == "view_u8_bgrx")
      return p.submit(
          strand::ImageView{f.bgrx.data(), w, h, strand::PixelType::U8, strand::PixelLayout::BGRA, 0});
    if (mode == "host_convert_u8_bgrx")  // what submit(ImageView) did before the convert stage
      return p.submit(strand::toGreyImage(
          strand::ImageView{f.bgrx.data(), w, h, strand::PixelType::U8, strand::PixelLayout::BGRA, 0}));
    if (mode == "device_f32_grey") return p.submit(strand::DeviceImage{device.grey[k], w, h, 1});
    return p.submit(
        strand::DeviceFrameView{device.bgrx[k], w, h, strand::PixelType::U8, strand::PixelLayout::BGRA, 0});
  };
  std::vector<std::uint64_t> inFlight;
  std::vector<double> convertMs;
  Clock::time_point start;
  for (int i = 0; i < warmup + count; ++i) {
    if (i == warmup) {
      for (auto id : inFlight) p.wait(id);
      inFlight.clear();
      start = Clock::now();
    }
    inFlight.push_back(submit(i));
    if (inFlight.size() == 2) {
      const strand::FrameResult r = p.wait(inFlight.front());
      if (!r.stageTimes.empty() && r.stageTimes.front().label == "convert")
        convertMs.push_back(r.stageTimes.front().ms);
      inFlight.erase(inFlight.begin());
    }
  }
  for (auto id : inFlight) p.wait(id);
  const double seconds = std::chrono::duration<double>(Clock::now() - start).count();
  Json j;
  j["mode"] = mode;
  j["frames"] = count;
  j["fps"] = count / seconds;
  for (const strand::LatencyStats& s : p.latency()) {
    if (s.path.rfind("image ->", 0) == 0) {
      j["latency_median_ms"] = s.medianMs;
      j["latency_p90_ms"] = s.p90Ms;
    } else {
      j["stage_device_median_ms"][s.path] = s.medianMs;
    }
  }
  if (!convertMs.empty()) {
    std::sort(convertMs.begin(), convertMs.end());
    j["convert_device_median_ms"] = convertMs[convertMs.size() / 2];
  }
  return j;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"strand_embed_bench: Pipeline frames/s and latency per way of submitting a frame (JSON)"};
  std::vector<std::string> backends{"cpu", "vulkan", "opencl"};
  int width = 640, height = 480, count = 30, warmup = 3, rounds = 5;
  app.add_option("--backend", backends, "backends to run (absent ones are reported and skipped)");
  app.add_option("--width", width, "frame width")->check(CLI::PositiveNumber);
  app.add_option("--height", height, "frame height")->check(CLI::PositiveNumber);
  app.add_option("--frames", count, "timed frames per mode")->check(CLI::PositiveNumber);
  app.add_option("--warmup", warmup, "untimed frames first")->check(CLI::NonNegativeNumber);
  app.add_option("--rounds", rounds, "rounds over all modes; medians are reported")
      ->check(CLI::PositiveNumber);
  CLI11_PARSE(app, argc, argv);

  std::vector<Frame> frames;
  for (int i = 0; i < 4; ++i) frames.push_back(makeFrame(width, height, i));
  Json out;
  out["bench"] = "strand_embed_bench";
  out["size"] = std::to_string(width) + "x" + std::to_string(height);
  out["pipeline"] = "frangi sigma 2, readback vesselness, 2 frames in flight";
  for (const std::string& name : backends) {
    Json b;
    b["backend"] = name;
    try {
      strand::DeviceRequest bo;
      bo.backend = name;
      auto backend = strand::createBackend(bo);
      b["device"] = backend->info().name;
      DeviceFrames device;
      for (const Frame& f : frames) {
        device.grey.push_back(uploaded(*backend, f.grey.data(), f.grey.bytes()));
        device.bgrx.push_back(uploaded(*backend, f.bgrx.data(), f.bgrx.size()));
      }
      // Rounds alternate the modes, so drift in the machine's load spreads
      // over all of them; each number is the median over the rounds.
      const std::vector<std::string> modes{"image",           "view_u8_grey",
                                           "view_u8_bgrx",    "host_convert_u8_bgrx",
                                           "device_f32_grey", "device_u8_bgrx"};
      std::vector<std::vector<Json>> runs(modes.size());
      for (int round = 0; round < rounds; ++round) {
        for (std::size_t m = 0; m < modes.size(); ++m)
          runs[m].push_back(runMode(*backend, modes[m], frames, device, width, height, count, warmup));
      }
      for (std::size_t m = 0; m < modes.size(); ++m) {
        Json j;
        j["mode"] = modes[m];
        j["frames"] = count;
        j["rounds"] = rounds;
        for (const char* key : {"fps", "latency_median_ms", "latency_p90_ms", "convert_device_median_ms"}) {
          std::vector<double> v;
          for (const Json& r : runs[m])
            if (r.contains(key)) v.push_back(r[key].get<double>());
          if (v.empty()) continue;
          std::sort(v.begin(), v.end());
          j[key] = v[v.size() / 2];
        }
        b["modes"].push_back(j);
      }
    } catch (const strand::Error& e) {
      b["skipped"] = e.what();
    }
    out["backends"].push_back(b);
  }
  std::cout << out.dump(2) << "\n";
  return 0;
}
