// strand_soak: the soak benchmark of issue 13 (a benchmark, not a timed
// test). Per backend, N frames (default 10 000) of Frangi + the directional
// blur, and a smaller number of optical-flow frames, go through the Pipeline
// with two frames in flight, and then several pipelines on several threads
// share the backend for the same number of frames. Every output is compared
// bit for bit with a serial run of the same input (the inputs cycle through
// a few synthetic frames), RSS is sampled from /proc/self/statm and device
// memory from the engine's own count of live device bytes (every backend's
// allocation budget; lavapipe has no VK_EXT_memory_budget). One JSON object
// goes to stdout; the exit code is 0 when every backend passes: no output
// differs, RSS grows by less than --max-rss-growth-mb between the end of the
// warm-up and the end, and live device bytes end where the warm-up left them.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <deque>
#include <fstream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "core/device_memory_budget.hpp"
#include "strand/device.hpp"
#include "strand/directional_blur.hpp"
#include "strand/error.hpp"
#include "strand/frangi.hpp"
#include "strand/optical_flow.hpp"
#include "strand/pipeline.hpp"

namespace {

using strand::Backend;
using strand::FrameResult;
using strand::Image;
using strand::Pipeline;
using strand::PipelineOptions;
using Json = nlohmann::ordered_json;
using Clock = std::chrono::steady_clock;

constexpr int kDistinctFrames = 8;  // inputs cycle through these

std::uint64_t residentBytes() {
  std::uint64_t size = 0, resident = 0;
  std::ifstream("/proc/self/statm") >> size >> resident;
  return resident * static_cast<std::uint64_t>(sysconf(_SC_PAGESIZE));
}

double mib(std::uint64_t bytes) {
  return static_cast<double>(bytes) / (1024.0 * 1024.0);
}

// A moving bright curve over a little texture; frame k of the cycle.
Image frameOf(int w, int h, int k) {
  Image img(w, h, 1);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const float cy = 0.5f * static_cast<float>(h) +
                       0.2f * static_cast<float>(h) *
                           std::sin(0.05f * static_cast<float>(x) + 0.35f * static_cast<float>(k));
      const float d = (static_cast<float>(y) - cy) / 2.5f;
      img.row(y)[x] =
          0.2f + 0.6f * std::exp(-d * d) + 0.05f * std::sin(0.3f * static_cast<float>(x + 2 * y + k));
    }
  }
  return img;
}

bool sameOutputs(const FrameResult& a, const FrameResult& b) {
  if (a.outputs.size() != b.outputs.size()) return false;
  for (const auto& [port, img] : a.outputs) {
    const auto it = b.outputs.find(port);
    if (it == b.outputs.end() || it->second.bytes() != img.bytes()) return false;
    if (std::memcmp(it->second.data(), img.data(), img.bytes()) != 0) return false;
  }
  return true;
}

// One kind of work: how to build its pipeline and what to submit for frame k.
struct Work {
  std::string name;
  std::function<std::unique_ptr<Pipeline>(Backend&)> make;
  std::function<std::map<std::string, Image>(int)> inputs;
};

Work frangiBlur(int w, int h, const std::vector<Image>& frames) {
  return {
      "frangi_blur",
      [w, h](Backend& b) {
        PipelineOptions o;
        o.readback = {"vesselness", "blurred_direction"};
        auto p = std::make_unique<Pipeline>(b, w, h, o);
        p->add(strand::makeFrangiStage({})).add(strand::makeDirectionalBlurStage({}));
        return p;
      },
      [&frames](int k) {
        return std::map<std::string, Image>{{"image", frames[static_cast<std::size_t>(k % kDistinctFrames)]}};
      }};
}

Work flow(int w, int h, const std::vector<Image>& frames) {
  return {"flow",
          [w, h](Backend& b) {
            PipelineOptions o;
            o.inputs = {{"previous", 1}, {"image", 1}};
            o.readback = {"flow"};
            auto p = std::make_unique<Pipeline>(b, w, h, o);
            p->add(strand::makeOpticalFlowStage({}));
            return p;
          },
          [&frames](int k) {
            return std::map<std::string, Image>{
                {"previous", frames[static_cast<std::size_t>(k % kDistinctFrames)]},
                {"image", frames[static_cast<std::size_t>((k + 1) % kDistinctFrames)]}};
          }};
}

// The serial result of each distinct input, on a one-slot pipeline.
std::vector<FrameResult> referenceOf(Backend& backend, const Work& work) {
  auto p = work.make(backend);
  std::vector<FrameResult> ref;
  for (int k = 0; k < kDistinctFrames; ++k) ref.push_back(p->wait(p->submit(work.inputs(k))));
  return ref;
}

struct SoakOptions {
  int warmup = 200;
  int sampleEvery = 100;
  double maxRssGrowthMiB = 16.0;
};

// `frames` frames of `work` through one pipeline, two in flight.
Json soak(Backend& backend, const Work& work, int frames, const std::vector<FrameResult>& ref,
          const SoakOptions& opt) {
  const strand::DeviceMemoryBudget* budget = strand::deviceMemoryBudget(backend);
  const auto deviceBytes = [&] { return budget != nullptr ? budget->liveBytes() : 0; };
  auto p = work.make(backend);
  std::deque<std::pair<std::uint64_t, int>> pending;
  int mismatches = 0;
  std::uint64_t rssWarm = 0, rssMax = 0, devWarm = 0;
  Json samples = Json::array();
  const auto finishOldest = [&] {
    const auto [id, k] = pending.front();
    pending.pop_front();
    if (!sameOutputs(p->wait(id), ref[static_cast<std::size_t>(k % kDistinctFrames)])) ++mismatches;
  };
  const auto t0 = Clock::now();
  const std::uint64_t rssStart = residentBytes();
  for (int k = 0; k < frames; ++k) {
    if (pending.size() == 2) finishOldest();
    pending.emplace_back(p->submit(work.inputs(k)), k);
    if (k + 1 == std::min(opt.warmup, frames)) {
      rssWarm = residentBytes();
      devWarm = deviceBytes();
    }
    if ((k + 1) % opt.sampleEvery == 0 || k + 1 == frames) {
      const std::uint64_t rss = residentBytes();
      rssMax = std::max(rssMax, rss);
      samples.push_back({k + 1, rss, deviceBytes()});
      // Progress on stderr, so that a long soak can be watched (and read if it is cut short).
      std::fprintf(stderr, "strand_soak: %s %s frame %d rss %.2f MiB device %llu bytes\n",
                   strand::toString(backend.kind()), work.name.c_str(), k + 1, mib(rss),
                   static_cast<unsigned long long>(deviceBytes()));
    }
  }
  while (!pending.empty()) finishOldest();
  const double seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  const std::uint64_t rssEnd = residentBytes(), devEnd = deviceBytes();
  const double growth = mib(rssEnd) - mib(rssWarm);
  const bool pass = mismatches == 0 && growth < opt.maxRssGrowthMiB && devEnd == devWarm;
  Json j;
  j["frames"] = frames;
  j["seconds"] = seconds;
  j["frames_per_s"] = frames / seconds;
  j["mismatches"] = mismatches;
  j["rss_mib"] = {{"start", mib(rssStart)},
                  {"after_warmup", mib(rssWarm)},
                  {"end", mib(rssEnd)},
                  {"max", mib(rssMax)},
                  {"growth_after_warmup", growth}};
  j["device_bytes"] = {
      {"after_warmup", devWarm}, {"end", devEnd}, {"peak", budget != nullptr ? budget->peakBytes() : 0}};
  j["samples"] = {{"columns", {"frame", "rss_bytes", "device_bytes"}}, {"rows", samples}};
  j["pass"] = pass;
  return j;
}

// `threads` threads, each with `perThread` pipelines of `work` on the one
// backend, submissions interleaved, `frames` frames in all; every output
// against the serial reference.
Json threads(Backend& backend, const Work& work, int threadCount, int perThread, int frames,
             const std::vector<FrameResult>& ref) {
  std::vector<int> mismatches(static_cast<std::size_t>(threadCount), 0);
  std::vector<std::string> errors(static_cast<std::size_t>(threadCount));
  const int each = std::max(1, frames / (threadCount * perThread));
  const auto t0 = Clock::now();
  const std::uint64_t rssBefore = residentBytes();
  std::vector<std::thread> pool;
  for (int t = 0; t < threadCount; ++t) {
    pool.emplace_back([&, t] {
      try {
        std::vector<std::unique_ptr<Pipeline>> ps;
        for (int i = 0; i < perThread; ++i) ps.push_back(work.make(backend));
        std::vector<std::deque<std::pair<std::uint64_t, int>>> pending(static_cast<std::size_t>(perThread));
        for (int k = 0; k < each; ++k) {
          for (int i = 0; i < perThread; ++i) {
            auto& q = pending[static_cast<std::size_t>(i)];
            Pipeline& p = *ps[static_cast<std::size_t>(i)];
            if (q.size() == 2) {
              const auto [id, kk] = q.front();
              q.pop_front();
              if (!sameOutputs(p.wait(id), ref[static_cast<std::size_t>(kk % kDistinctFrames)]))
                ++mismatches[static_cast<std::size_t>(t)];
            }
            const int input = k + 3 * t + i;  // threads and pipelines on different frames at once
            q.emplace_back(p.submit(work.inputs(input)), input);
          }
        }
        for (int i = 0; i < perThread; ++i) {
          auto& q = pending[static_cast<std::size_t>(i)];
          while (!q.empty()) {
            const auto [id, kk] = q.front();
            q.pop_front();
            if (!sameOutputs(ps[static_cast<std::size_t>(i)]->wait(id),
                             ref[static_cast<std::size_t>(kk % kDistinctFrames)]))
              ++mismatches[static_cast<std::size_t>(t)];
          }
        }
      } catch (const std::exception& e) {
        errors[static_cast<std::size_t>(t)] = e.what();
      }
    });
  }
  for (auto& th : pool) th.join();
  int total = 0;
  Json errs = Json::array();
  for (int t = 0; t < threadCount; ++t) {
    total += mismatches[static_cast<std::size_t>(t)];
    if (!errors[static_cast<std::size_t>(t)].empty()) errs.push_back(errors[static_cast<std::size_t>(t)]);
  }
  Json j;
  j["threads"] = threadCount;
  j["pipelines_per_thread"] = perThread;
  j["frames"] = each * threadCount * perThread;
  j["seconds"] = std::chrono::duration<double>(Clock::now() - t0).count();
  j["mismatches"] = total;
  j["errors"] = errs;
  j["rss_mib"] = {{"before", mib(rssBefore)}, {"after", mib(residentBytes())}};
  j["pass"] = total == 0 && errs.empty();
  return j;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> backends{"cpu", "vulkan", "opencl"};
  std::string size = "128x96";
  int frames = 10000, flowFrames = 200, threadCount = 3, perThread = 2, threadFrames = -1;
  SoakOptions opt;
  CLI::App app{
      "strand_soak: RSS and device memory over a long run, and several pipelines on several threads"};
  app.add_option("--backends", backends, "backends to soak, in order (an absent one is reported and skipped)")
      ->delimiter(',')
      ->capture_default_str();
  app.add_option("--size", size, "frame size WxH")->capture_default_str();
  app.add_option("--frames", frames, "Frangi + blur frames per backend")->capture_default_str();
  app.add_option("--flow-frames", flowFrames, "optical-flow frames per backend")->capture_default_str();
  app.add_option("--threads", threadCount, "threads sharing the backend in the identity check")
      ->capture_default_str();
  app.add_option("--pipelines-per-thread", perThread)->capture_default_str();
  app.add_option("--thread-frames", threadFrames, "frames in all in the identity check (default: --frames)");
  app.add_option("--warmup", opt.warmup, "frames before the RSS and device-memory baseline")
      ->capture_default_str();
  app.add_option("--sample-every", opt.sampleEvery, "frames between samples")->capture_default_str();
  app.add_option("--max-rss-growth-mb", opt.maxRssGrowthMiB, "RSS growth (MiB) after the warm-up that fails")
      ->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  if (threadFrames < 0) threadFrames = frames;
  try {
    int w = 0, h = 0;
    strand::require(std::sscanf(size.c_str(), "%dx%d", &w, &h) == 2 && w >= 16 && h >= 16,
                    strand::ErrorCode::InvalidArgument, "--size",
                    "expected WxH of at least 16x16, got " + size);
    strand::require(frames >= 1 && flowFrames >= 0 && threadCount >= 1 && perThread >= 1 && opt.warmup >= 1 &&
                        opt.sampleEvery >= 1,
                    strand::ErrorCode::InvalidArgument, "counts",
                    "frame counts and --threads must be positive");
    std::vector<Image> inputs;
    for (int k = 0; k < kDistinctFrames; ++k) inputs.push_back(frameOf(w, h, k));
    const Work fb = frangiBlur(w, h, inputs), of = flow(w, h, inputs);
    Json out;
    out["benchmark"] = "soak";
    out["size"] = size;
    out["max_rss_growth_mib"] = opt.maxRssGrowthMiB;
    Json results = Json::array();
    bool pass = true;
    for (const std::string& name : backends) {
      std::string why;
      if (strand::enumerateDevices(strand::parseBackendKind(name), &why).empty()) {
        results.push_back({{"backend", name}, {"skipped", why}});
        continue;
      }
      strand::DeviceRequest req;
      req.backend = name;
      auto backend = strand::createBackend(req);
      Json r;
      r["backend"] = name;
      r["device"] = backend->info().name;
      r["frangi_blur"] = soak(*backend, fb, frames, referenceOf(*backend, fb), opt);
      if (flowFrames > 0) {
        SoakOptions flowOpt = opt;
        flowOpt.warmup = std::min(opt.warmup, std::max(1, flowFrames / 10));
        flowOpt.sampleEvery = std::max(1, std::min(opt.sampleEvery, flowFrames / 10));
        r["flow"] = soak(*backend, of, flowFrames, referenceOf(*backend, of), flowOpt);
      }
      r["threads"] = threads(*backend, fb, threadCount, perThread, threadFrames, referenceOf(*backend, fb));
      const bool ok = r["frangi_blur"]["pass"].get<bool>() &&
                      (flowFrames == 0 || r["flow"]["pass"].get<bool>()) && r["threads"]["pass"].get<bool>();
      r["pass"] = ok;
      pass = pass && ok;
      results.push_back(r);
      std::fprintf(stderr, "strand_soak: %s %s\n", name.c_str(), ok ? "pass" : "FAIL");
    }
    out["backends"] = results;
    out["pass"] = pass;
    std::printf("%s\n", out.dump(1).c_str());
    return pass ? 0 : 1;
  } catch (const strand::Error& e) {
    std::fprintf(stderr, "strand_soak: error: %s\n", e.what());
    return 2;
  }
}
