// strand_bench: the benchmark suite. For each size and backend it times
// Frangi at one scale (sigma 2), Frangi at five scales (1, 1.5, 2, 3, 4), the
// directional blur alone (sigma 1.5, sign mode) and the five-scale Frangi +
// blur ("segment"), plus two CPU references of the Frangi stage: an
// OpenCV-composed baseline (sepFilter2D x3 + eigen loop) and scikit-image's
// frangi. Writes DIR/bench.json and DIR/bench.md and prints the table and the
// target checks.
//
//   strand_bench [--out DIR] [--sizes 640x480,1920x1080] [--frames N]
//                [--backends cpu,vulkan,opencl] [--no-skimage] [--in-flight 1|2]
//
// Stage times are the stage timers of frames run one at a time (--in-flight
// 1, the default, as `strand bench`). With two frames in flight the next
// frame is recorded while one runs; the cpu backend then runs two frames at
// once on the same cores, and each frame's timer also counts the other
// frame's work. The cases are benchmarks of the stage registry
// (strand/stage_registry.hpp, group "segmentation").
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/core/version.hpp>

#include "opencv_baseline.hpp"
#include "strand/cli/app.hpp"
#include "strand/device.hpp"
#include "strand/error.hpp"
#include "strand/eval/bench_inputs.hpp"
#include "strand/eval/machine_info.hpp"
#include "strand/eval/stage_bench.hpp"
#include "strand/eval/stage_params_json.hpp"
#include "strand/eval/synthetic_scene.hpp"
#include "strand/io/convert.hpp"
#include "strand/io/image_io.hpp"
#include "strand/io/json.hpp"
#include "strand/segmentation.hpp"
#include "strand/stages.hpp"

#ifndef STRAND_BENCH_SOURCE_DIR
#define STRAND_BENCH_SOURCE_DIR "bench"
#endif

namespace fs = std::filesystem;
using strand::eval::StageBenchConfig;
using strand::eval::StageBenchResult;
using strand::io::Json;

namespace {

constexpr std::uint32_t kSceneSeed = strand::eval::kBenchSceneSeed;
const char* kPython = "/usr/bin/python3";  // Debian's, with python3-skimage

struct Case {
  std::string id;     // frangi-1 | frangi-5 | blur | segment
  std::string stage;  // a benchmark of the stage registry
  std::vector<float> sigmas;
};

const std::vector<float> kOneScale{2.0f};
const std::vector<float> kFiveScales{1.0f, 1.5f, 2.0f, 3.0f, 4.0f};

// The registry's segmentation benchmarks; frangi runs at one and at five
// scales, the blur alone after a one-scale Frangi (only the blur's timer
// counts), segment at five scales. A benchmark registered later runs once at
// one scale.
std::vector<Case> segmentationCases() {
  std::vector<Case> out;
  for (const strand::BenchEntry* b : strand::benchRegistry("segmentation")) {
    if (b->name == "frangi") {
      out.push_back({"frangi-1", "frangi", kOneScale});
      out.push_back({"frangi-5", "frangi", kFiveScales});
    } else if (b->name == "segment") {
      out.push_back({"segment", "segment", kFiveScales});
    } else {
      out.push_back({b->name, b->name, kOneScale});
    }
  }
  return out;
}

const std::vector<Case> kCases = segmentationCases();

struct Row {
  std::string caseId;
  std::vector<float> sigmas;
  StageBenchResult r;
  std::string error;       // non-empty: the measurement failed
  double filterMs = -1.0;  // opencv baseline: median time in sepFilter2D
  bool cpuDriver = false;  // a vulkan/opencl device that is a CPU driver (lavapipe, PoCL)
  bool ok() const { return error.empty(); }
};

std::string sigmaList(const std::vector<float>& s) {
  std::string out;
  char buf[32];
  for (std::size_t i = 0; i < s.size(); ++i) {
    std::snprintf(buf, sizeof buf, "%g", static_cast<double>(s[i]));
    out += (i ? "," : "") + std::string(buf);
  }
  return out;
}

// The sigmas column: Frangi's scales, plus the blur's sigma where a blur runs.
std::string caseSigmas(const std::string& caseId, const std::vector<float>& s);

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

std::string caseSigmas(const std::string& caseId, const std::vector<float>& s) {
  if (caseId == "blur") return "blur 1.5 (fed by frangi " + sigmaList(s) + ")";
  if (caseId == "segment") return sigmaList(s) + " + blur 1.5";
  return sigmaList(s);
}

std::vector<std::string> splitComma(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ',')) {
    if (!item.empty()) out.push_back(item);
  }
  return out;
}

std::string shellQuote(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

// Frame counts that keep the whole default run to a few minutes on a
// 2-core machine, where lavapipe and PoCL are CPU drivers too.
struct FramePlan {
  int frames, warmup;
};
FramePlan planFor(const strand::DeviceInfo& info, int w, int h, int override) {
  const bool big = static_cast<long>(w) * h > 1'000'000;
  FramePlan p{};
  if (info.backend == strand::BackendKind::Cpu) {
    p = big ? FramePlan{10, 2} : FramePlan{20, 3};
  } else if (info.type == strand::DeviceType::Cpu) {
    p = big ? FramePlan{5, 2} : FramePlan{10, 3};
  } else {
    p = big ? FramePlan{30, 5} : FramePlan{50, 5};
  }
  if (override > 0) p.frames = override;
  return p;
}

double median(std::vector<double> v) {
  return strand::eval::medianP90(std::move(v)).first;
}

// The python script's output: one JSON object. Throws with the text when it
// is not JSON, so a python warning or traceback on stdout shows up as such.
Json parseSkimageOutput(const std::string& text, const std::string& script) {
  try {
    return Json::parse(text);
  } catch (const Json::parse_error& e) {
    throw std::runtime_error("output of " + script + " is not valid JSON (" + e.what() + "): " + text);
  }
}
std::optional<double> numberField(const Json& doc, const char* key) {
  const auto it = doc.find(key);
  if (it == doc.end() || !it->is_number()) return std::nullopt;
  return it->get<double>();
}
std::string stringField(const Json& doc, const char* key) {
  const auto it = doc.find(key);
  return it != doc.end() && it->is_string() ? it->get<std::string>() : "?";
}

class Bench {
 public:
  Bench(fs::path out, std::vector<std::pair<int, int>> sizes, int frames, std::vector<std::string> backends,
        bool skimage, int inFlight)
      : out_(std::move(out)),
        sizes_(std::move(sizes)),
        frames_(frames),
        backends_(std::move(backends)),
        skimage_(skimage),
        inFlight_(inFlight) {}

  int run();

 private:
  void progress(const std::string& what) {
    ++step_;
    std::fprintf(stderr, "[%d/%d] %s ... ", step_, totalSteps_, what.c_str());
    std::fflush(stderr);
  }
  void done(const Row& row) {
    if (row.ok()) {
      std::fprintf(stderr, "median %.2f ms, p90 %.2f ms (%d frames, %.1f s elapsed)\n", row.r.medianMs,
                   row.r.p90Ms, row.r.frames, elapsed());
    } else {
      std::fprintf(stderr, "FAILED: %s\n", row.error.c_str());
    }
  }
  double elapsed() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }

  void openBackends();
  void benchBackend(strand::Backend& backend, int w, int h);
  void benchOpenCv(int w, int h, const Case& c);
  void benchSkimage(int w, int h);
  void checkBaselineAgreement(int w, int h);
  const Row* find(const std::string& caseId, const std::string& backend, int w, int h) const;
  std::string table() const;
  std::string targets() const;
  void write() const;

  fs::path out_;
  std::vector<std::pair<int, int>> sizes_;
  int frames_;
  std::vector<std::string> backends_;
  bool skimage_;
  int inFlight_;
  std::string skimageWhy_;
  std::string loadBefore_ = strand::eval::loadAverage();

  std::vector<std::unique_ptr<strand::Backend>> open_;
  std::vector<std::string> notMeasured_;  // backends or baselines that did not run, and why
  std::vector<std::string> notes_;
  std::vector<Row> rows_;
  int step_ = 0, totalSteps_ = 0;
  bool failed_ = false;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
};

void Bench::openBackends() {
  const bool explicitList = !backends_.empty();
  std::vector<std::string> names =
      explicitList ? backends_ : std::vector<std::string>{"cpu", "vulkan", "opencl"};
  for (const std::string& name : names) {
    const strand::BackendKind kind = strand::parseBackendKind(name);
    std::string why;
    const auto devices = strand::enumerateDevices(kind, &why);
    if (devices.empty()) {
      const std::string msg = name + ": not available (" + (why.empty() ? "no device" : why) + ")";
      std::fprintf(stderr, "strand_bench: %s\n", msg.c_str());
      notMeasured_.push_back(msg);
      if (explicitList) failed_ = true;  // asked for explicitly: a failure, not a skip
      continue;
    }
    try {
      strand::DeviceRequest req;
      req.backend = name;
      open_.push_back(strand::createBackend(req));
    } catch (const std::exception& e) {
      const std::string msg = name + ": could not be created (" + e.what() + ")";
      std::fprintf(stderr, "strand_bench: %s\n", msg.c_str());
      notMeasured_.push_back(msg);
      failed_ = true;
    }
  }
}

void Bench::benchBackend(strand::Backend& backend, int w, int h) {
  const FramePlan plan = planFor(backend.info(), w, h, frames_);
  for (const Case& c : kCases) {
    progress(std::to_string(w) + "x" + std::to_string(h) + " " + c.id + " on " +
             strand::toString(backend.kind()) + " (" + std::to_string(plan.frames) + " frames)");
    Row row;
    row.caseId = c.id;
    row.sigmas = c.sigmas;
    row.cpuDriver = backend.info().type == strand::DeviceType::Cpu;
    StageBenchConfig cfg;
    cfg.stage = c.stage;
    cfg.width = w;
    cfg.height = h;
    cfg.frames = plan.frames;
    cfg.warmup = plan.warmup;
    cfg.framesInFlight = inFlight_;
    strand::FrangiParams frangi;
    frangi.sigmas = c.sigmas;
    cfg.params["frangi"] = frangi;
    cfg.params["directional_blur"] = strand::BlurParams{1.5f, strand::BlurMode::Sign};
    try {
      row.r = strand::eval::benchStage(backend, cfg);
    } catch (const std::exception& e) {
      row.error = e.what();
      row.r.stage = c.stage;
      row.r.backend = strand::toString(backend.kind());
      row.r.device = backend.info().name;
      row.r.width = w;
      row.r.height = h;
      row.r.medianMs = row.r.p90Ms = row.r.mpixPerS = std::nan("");
      failed_ = true;
    }
    done(row);
    rows_.push_back(std::move(row));
  }
}

void Bench::benchOpenCv(int w, int h, const Case& c) {
  const bool big = static_cast<long>(w) * h > 1'000'000;
  const int frames = frames_ > 0 ? frames_ : (big ? 8 : 20);
  const int warmup = 2;
  progress(std::to_string(w) + "x" + std::to_string(h) + " " + c.id + " opencv-baseline (" +
           std::to_string(frames) + " frames)");
  const cv::Mat src = strand::io::toMat(strand::io::toGrey(strand::eval::makeSutureScene(w, h, kSceneSeed)));
  strand::FrangiParams params;
  params.sigmas = c.sigmas;
  strand::bench::BaselineScratch scratch = strand::bench::prepareBaseline(params);
  cv::Mat v;
  std::vector<double> total, filter;
  for (int i = 0; i < warmup + frames; ++i) {
    double f = 0;
    const auto t0 = std::chrono::steady_clock::now();
    strand::bench::opencvBaselineFrangi(src, params, scratch, v, &f);
    const double ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    if (i >= warmup) {
      total.push_back(ms);
      filter.push_back(f);
    }
  }
  Row row;
  row.caseId = c.id;
  row.sigmas = c.sigmas;
  row.r.stage = "frangi";
  row.r.backend = "opencv-baseline";
  row.r.device = std::string("OpenCV ") + CV_VERSION +
                 " sepFilter2D x3 + eigen loop (1 thread), cv threads " + std::to_string(cv::getNumThreads());
  // (sepFilter2D runs on the calling thread: its CPU time equals its wall time.)
  row.r.timing = "wall";
  row.r.width = w;
  row.r.height = h;
  row.r.frames = frames;
  row.r.params = {{"frangi", strand::eval::stageParamsJson("frangi", params)}};
  std::tie(row.r.medianMs, row.r.p90Ms) = strand::eval::medianP90(total);
  row.r.mpixPerS = w * static_cast<double>(h) / (row.r.medianMs * 1000.0);
  row.filterMs = median(filter);
  done(row);
  rows_.push_back(std::move(row));
}

void Bench::benchSkimage(int w, int h) {
  const bool big = static_cast<long>(w) * h > 1'000'000;
  const int runs = frames_ > 0 ? frames_ : (big ? 3 : 5);
  progress(std::to_string(w) + "x" + std::to_string(h) + " frangi-1 skimage (" + std::to_string(runs) +
           " runs)");
  Row row;
  row.caseId = "frangi-1";
  row.sigmas = kOneScale;
  row.r.stage = "frangi";
  row.r.backend = "skimage";
  row.r.device = "scikit-image frangi (python3)";
  row.r.timing = "wall";
  row.r.width = w;
  row.r.height = h;
  row.r.frames = runs;
  // skimage.filters.frangi's own parameters (bench/skimage_frangi.py): its
  // gamma (our c) defaults to half the maximum Hessian norm.
  row.r.params = {
      {"skimage.filters.frangi",
       {{"sigmas", {2}}, {"alpha", 0.5}, {"beta", 0.5}, {"gamma", "auto"}, {"black_ridges", false}}}};
  row.r.medianMs = row.r.p90Ms = row.r.mpixPerS = std::nan("");
  try {
    const fs::path png = out_ / ("scene_" + std::to_string(w) + "x" + std::to_string(h) + ".png");
    strand::io::writePicture(png.string(), strand::eval::makeSutureScene(w, h, kSceneSeed));
    const std::string script = std::string(STRAND_BENCH_SOURCE_DIR) + "/skimage_frangi.py";
    const std::string cmd = std::string(kPython) + " " + shellQuote(script) + " " + shellQuote(png.string()) +
                            " 2 " + std::to_string(runs);
    FILE* pipe = popen(cmd.c_str(), "r");
    if (!pipe) throw std::runtime_error("popen failed: " + cmd);
    std::string text;
    char buf[4096];
    while (std::fgets(buf, sizeof buf, pipe)) text += buf;
    const int status = pclose(pipe);
    if (status != 0) throw std::runtime_error("'" + cmd + "' exited with status " + std::to_string(status));
    const Json doc = parseSkimageOutput(text, script);
    const auto med = numberField(doc, "median_ms");
    const auto p90 = numberField(doc, "p90_ms");
    if (!med || !p90) throw std::runtime_error("unexpected output from " + script + ": " + text);
    row.r.medianMs = *med;
    row.r.p90Ms = *p90;
    row.r.mpixPerS = w * static_cast<double>(h) / (*med * 1000.0);
    row.r.device = "scikit-image " + stringField(doc, "skimage") + " frangi (python " +
                   stringField(doc, "python") + ", numpy " + stringField(doc, "numpy") + ")";
  } catch (const std::exception& e) {
    row.error = e.what();
    failed_ = true;
  }
  done(row);
  rows_.push_back(std::move(row));
}

// The baseline must compute what the cpu backend computes, or the
// comparison means nothing: compare V of both on the first size.
void Bench::checkBaselineAgreement(int w, int h) {
  strand::Backend* cpu = nullptr;
  for (auto& b : open_) {
    if (b->kind() == strand::BackendKind::Cpu) cpu = b.get();
  }
  if (!cpu) return;
  const strand::Image grey = strand::io::toGrey(strand::eval::makeSutureScene(w, h, kSceneSeed));
  const cv::Mat src = strand::io::toMat(grey);
  for (const auto& sigmas : {kOneScale, kFiveScales}) {
    strand::FrangiParams params;
    params.sigmas = sigmas;
    strand::bench::BaselineScratch scratch = strand::bench::prepareBaseline(params);
    cv::Mat v;
    strand::bench::opencvBaselineFrangi(src, params, scratch, v);
    const strand::Image ref = strand::segment(*cpu, grey, params).vesselness;
    double maxDiff = 0, maxV = 0;
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w; ++x) {
        maxDiff = std::max(maxDiff, static_cast<double>(std::fabs(v.at<float>(y, x) - ref.at(x, y))));
        maxV = std::max(maxV, static_cast<double>(ref.at(x, y)));
      }
    }
    notes_.push_back("OpenCV baseline vs cpu backend, sigmas " + sigmaList(sigmas) + " at " +
                     std::to_string(w) + "x" + std::to_string(h) + ": max |dV| = " + fmt("%.3g", maxDiff) +
                     " (max V " + fmt("%.3g", maxV) + ")");
  }
}

const Row* Bench::find(const std::string& caseId, const std::string& backend, int w, int h) const {
  for (const Row& r : rows_) {
    if (r.ok() && r.caseId == caseId && r.r.backend == backend && r.r.width == w && r.r.height == h)
      return &r;
  }
  return nullptr;
}

std::string Bench::table() const {
  std::string t =
      "| size | stage | sigmas | backend | device | frames | median ms | p90 ms | Mpix/s | timing | vs cpu "
      "|\n"
      "|---|---|---|---|---|---:|---:|---:|---:|---|---:|\n";
  for (const Row& row : rows_) {
    const auto& r = row.r;
    std::string ratio = "";
    if (const Row* cpu = find(row.caseId, "cpu", r.width, r.height); cpu && row.ok() && r.backend != "cpu") {
      ratio = fmt("%.2fx", r.medianMs / cpu->r.medianMs);
    }
    std::string device = r.device;
    if (row.filterMs >= 0) device += fmt("; %.1f ms in sepFilter2D", row.filterMs);
    t += "| " + std::to_string(r.width) + "x" + std::to_string(r.height) + " | " + row.caseId + " | " +
         caseSigmas(row.caseId, row.sigmas) + " | " + r.backend + " | " + device + " | ";
    if (row.ok()) {
      t += std::to_string(r.frames) + " | " + fmt("%.2f", r.medianMs) + " | " + fmt("%.2f", r.p90Ms) + " | " +
           fmt("%.1f", r.mpixPerS) + " | " + r.timing + " | " + ratio + " |\n";
    } else {
      t += "- | FAILED: " + row.error + " | | | | |\n";
    }
  }
  return t;
}

std::string Bench::targets() const {
  std::string t = "| target | measured | met? |\n|---|---|---|\n";
  auto rowFor = [&](const std::string& target, const std::string& measured, std::optional<bool> met) {
    t += "| " + target + " | " + measured + " | " + (met ? (*met ? "yes" : "**no**") : "n/a") + " |\n";
  };
  auto missing = [&](const std::string& what) { return "not measured (" + what + ")"; };
  const int w = 640, h = 480;
  const bool have640 = std::find(sizes_.begin(), sizes_.end(), std::make_pair(w, h)) != sizes_.end();

  // cpu vs scikit-image and vs the OpenCV baseline, at 640x480.
  {
    const std::string target = "640x480 frangi sigma=2: cpu >= 20x faster than skimage";
    const Row* cpu = find("frangi-1", "cpu", w, h);
    const Row* sk = find("frangi-1", "skimage", w, h);
    if (cpu && sk) {
      const double speedup = sk->r.medianMs / cpu->r.medianMs;
      rowFor(target,
             "skimage " + fmt("%.2f", sk->r.medianMs) + " ms / cpu " + fmt("%.2f", cpu->r.medianMs) +
                 " ms = " + fmt("%.1fx", speedup),
             speedup >= 20.0);
    } else {
      rowFor(target,
             missing(!have640 ? "640x480 not in --sizes"
                     : !cpu   ? "no cpu result"
                              : (skimageWhy_.empty() ? "skimage run failed" : skimageWhy_)),
             std::nullopt);
    }
  }
  // cpu >= 2x faster than the OpenCV baseline (issue 12). The baseline has
  // no blur, so "segment" (5 scales + blur) is set against its 5 scales.
  struct BaselineTarget {
    const char* cpuCase;
    const char* baselineCase;
    int width, height;
    const char* note;
  };
  for (const BaselineTarget& b :
       {BaselineTarget{"frangi-1", "frangi-1", 640, 480, ""},
        BaselineTarget{"frangi-5", "frangi-5", 640, 480, " (5 scales; extra)"},
        BaselineTarget{"segment", "frangi-5", 1920, 1080, " (cpu 5 scales + blur vs baseline 5 scales)"}}) {
    const std::string size = std::to_string(b.width) + "x" + std::to_string(b.height);
    const std::string target = size + " " + b.cpuCase + ": cpu >= 2x faster than OpenCV baseline" + b.note;
    const Row* cpu = find(b.cpuCase, "cpu", b.width, b.height);
    const Row* cv = find(b.baselineCase, "opencv-baseline", b.width, b.height);
    const bool haveSize =
        std::find(sizes_.begin(), sizes_.end(), std::make_pair(b.width, b.height)) != sizes_.end();
    if (cpu && cv) {
      const double speedup = cv->r.medianMs / cpu->r.medianMs;
      rowFor(target,
             "baseline " + fmt("%.2f", cv->r.medianMs) + " ms / cpu " + fmt("%.2f", cpu->r.medianMs) +
                 " ms = " + fmt("%.2fx", speedup),
             speedup >= 2.0);
    } else {
      rowFor(target, missing(!haveSize ? size + " not in --sizes" : "cpu or baseline result missing"),
             std::nullopt);
    }
  }

  // GPU backends on CPU drivers, per stage and size.
  struct GpuTarget {
    std::string backend;
    const char* driver;
    double limit;
  };
  for (const GpuTarget& g : {GpuTarget{"opencl", "PoCL", 3.0}, GpuTarget{"vulkan", "lavapipe", 10.0}}) {
    for (const auto& [sw, sh] : sizes_) {
      for (const Case& c : kCases) {
        const Row* cpu = find(c.id, "cpu", sw, sh);
        const Row* gpu = find(c.id, g.backend, sw, sh);
        std::string target = std::to_string(sw) + "x" + std::to_string(sh) + " " + c.id + ": " + g.backend;
        if (gpu) {
          target += std::string(" (") + (gpu->cpuDriver ? g.driver : gpu->r.device.c_str()) + ")";
        }
        target += " within " + fmt("%g", g.limit) + "x of cpu";
        if (cpu && gpu) {
          const double ratio = gpu->r.medianMs / cpu->r.medianMs;
          rowFor(target,
                 g.backend + " " + fmt("%.2f", gpu->r.medianMs) + " ms / cpu " +
                     fmt("%.2f", cpu->r.medianMs) + " ms = " + fmt("%.2fx", ratio),
                 ratio <= g.limit);
        } else {
          rowFor(target,
                 missing(!gpu ? g.backend + " not run: unavailable, not in --backends, or failed"
                              : "cpu result missing"),
                 std::nullopt);
        }
      }
    }
  }
  return t;
}

void Bench::write() const {
  Json arr = Json::array();
  for (const Row& row : rows_) {
    Json j = row.r.toJson();
    j["case"] = row.caseId;
    j["scales"] = row.sigmas.size();
    j["sigmas"] = sigmaList(row.sigmas);
    if (row.filterMs >= 0) j["filter_median_ms"] = row.filterMs;
    if (row.r.backend == "cpu" || row.r.backend == "vulkan" || row.r.backend == "opencl") {
      j["frames_in_flight"] = inFlight_;
    }
    if (!row.ok()) j["error"] = row.error;
    arr.push_back(std::move(j));
  }
  const fs::path jsonPath = out_ / "bench.json";
  std::ofstream(jsonPath) << strand::io::dumpJson(arr, 2) << "\n";

  std::time_t now = std::time(nullptr);
  char date[64];
  std::strftime(date, sizeof date, "%Y-%m-%d %H:%M %Z", std::localtime(&now));
  std::string md = "# Strand benchmark\n\n";
  md += std::string("- ") + date + ", " + strand::eval::cpuModel() + ", " +
        std::to_string(std::thread::hardware_concurrency()) + " hardware threads, OpenCV " + CV_VERSION +
        ", load average " + loadBefore_ + " before / " + strand::eval::loadAverage() + " after, run took " +
        fmt("%.0f", elapsed()) + " s\n";
  md +=
      "- timing `device`: the stage's own timers (cpu: steady clock around the stage; vulkan: timestamp "
      "queries; "
      "opencl: profiling events), upload and readback excluded, " +
      std::to_string(inFlight_) +
      " frame(s) in flight. `wall`: steady clock / perf_counter around the "
      "computation only.\n";
  md +=
      "- frangi-1: sigma 2; frangi-5: sigmas 1,1.5,2,3,4; blur: directional blur alone (sigma 1.5, sign "
      "mode, "
      "fed by frangi sigma 2, only the blur timed); segment: frangi-5 + blur. Synthetic suture scene, seed "
      "11.\n";
  md += "- vs cpu: median / cpu backend's median for the same stage and size (> 1: slower than cpu).\n\n";
  md += table();
  md += "\n## Targets\n\n" + targets();
  if (!notMeasured_.empty() || !notes_.empty()) md += "\n## Notes\n\n";
  for (const auto& n : notMeasured_) md += "- not measured: " + n + "\n";
  for (const auto& n : notes_) md += "- " + n + "\n";
  std::ofstream(out_ / "bench.md") << md;
  std::printf("%s\n", md.c_str());
  std::printf("wrote %s and %s\n", jsonPath.string().c_str(), (out_ / "bench.md").string().c_str());
}

int Bench::run() {
  fs::create_directories(out_);
  openBackends();
  if (skimage_) {
    const std::string probe = std::string(kPython) + " -c 'import skimage' >/dev/null 2>&1";
    if (std::system(probe.c_str()) != 0) {
      skimage_ = false;
      skimageWhy_ = std::string(kPython) + " cannot import skimage (install python3-skimage)";
    }
  } else {
    skimageWhy_ = "skipped with --no-skimage";
  }
  if (!skimageWhy_.empty()) {
    std::fprintf(stderr, "strand_bench: skimage baseline: %s\n", skimageWhy_.c_str());
    notMeasured_.push_back("skimage: " + skimageWhy_);
  }
  totalSteps_ = static_cast<int>(sizes_.size()) *
                (static_cast<int>(open_.size() * kCases.size()) + 2 + (skimage_ ? 1 : 0));
  for (const auto& [w, h] : sizes_) {
    for (auto& b : open_) benchBackend(*b, w, h);
    for (const Case& c : kCases) {
      if (c.stage == "frangi") benchOpenCv(w, h, c);  // the baselines time Frangi alone
    }
    if (skimage_) benchSkimage(w, h);
  }
  if (!sizes_.empty()) {
    try {
      checkBaselineAgreement(sizes_.front().first, sizes_.front().second);
    } catch (const std::exception& e) {
      notes_.push_back(std::string("baseline agreement check failed: ") + e.what());
      failed_ = true;
    }
  }
  std::fprintf(stderr, "strand_bench: done in %.1f s\n", elapsed());
  write();
  return failed_ ? 1 : 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    namespace cli = strand::cli;
    CLI::App app(
        "The benchmark suite: Frangi, blur and segment on every backend next to the OpenCV and "
        "scikit-image baselines; writes DIR/bench.json and DIR/bench.md",
        "strand_bench");
    app.formatter(cli::helpFormatter());
    app.option_defaults()->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
    std::string out = "out/bench", sizesText = "640x480,1920x1080";
    std::optional<int> frames;
    std::optional<std::string> backendsText;
    bool noSkimage = false;
    int inFlight = 1;
    cli::addText(app, "--out", out, "output directory")->type_name("DIR");
    cli::addText(app, "--sizes", sizesText, "frame sizes")->type_name("WxH,...");
    cli::addInt(app, "--frames", frames, "timed frames per run (default: per backend)")->type_name("N");
    cli::addText(app, "--backends", backendsText, "the backends to run (default: all available)")
        ->type_name("cpu,vulkan,opencl");
    app.add_flag("--no-skimage", noSkimage, "skip the scikit-image baseline");
    cli::addInt(app, "--in-flight", inFlight, "1: frames one at a time; 2: as strand bench")
        ->type_name("1|2");
    if (const auto code = cli::parseProgram(app, argc, argv)) return *code;

    std::vector<std::pair<int, int>> sizes;
    for (const auto& s : splitComma(sizesText)) {
      sizes.push_back(cli::parseSize(s));
    }
    strand::require(!frames || *frames >= 1, strand::ErrorCode::InvalidArgument, "--frames",
                    "must be at least 1");
    std::vector<std::string> backends;
    if (backendsText) backends = splitComma(*backendsText);
    strand::require(inFlight == 1 || inFlight == 2, strand::ErrorCode::InvalidArgument, "--in-flight",
                    "must be 1 (frames one at a time) or 2 (as strand bench)");
    Bench bench(out, sizes, frames.value_or(0), backends, !noSkimage, inFlight);
    return bench.run();
  } catch (const strand::Error& e) {
    std::fprintf(stderr, "strand_bench: %s\n", e.what());
    return e.code() == strand::ErrorCode::InvalidArgument ? 2 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "strand_bench: %s\n", e.what());
    return 1;
  }
}
