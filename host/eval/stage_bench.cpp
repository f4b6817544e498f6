#include "strand/eval/stage_bench.hpp"

#include <algorithm>

#include "strand/error.hpp"
#include "strand/eval/bench_inputs.hpp"
#include "strand/eval/stage_params_json.hpp"
#include "strand/frames_in_flight.hpp"
#include "strand/pipeline.hpp"

namespace strand::eval {

std::pair<double, double> medianP90(std::vector<double> v) {
  if (v.empty()) return {0.0, 0.0};
  std::sort(v.begin(), v.end());
  const std::size_t p90 =
      std::min(v.size() - 1, static_cast<std::size_t>(0.9 * static_cast<double>(v.size())));
  return {v[v.size() / 2], v[p90]};
}

io::Json StageBenchResult::toJson() const {
  io::Json j;
  j["stage"] = stage;
  j["backend"] = backend;
  j["device"] = device;
  j["width"] = width;
  j["height"] = height;
  j["frames"] = frames;
  j["median_ms"] = medianMs;
  j["p90_ms"] = p90Ms;
  j["mpix_per_s"] = mpixPerS;
  j["timing"] = timing;
  if (framesInFlight > 0) {
    j["warmup"] = warmup;
    j["frames_in_flight"] = framesInFlight;
  }
  if (!params.is_null()) j["params"] = params;
  if (!input.empty()) {
    j["input"] = input;
    j["input_kind"] = inputKind;
    j["input_frames"] = inputFrames;
  } else {
    j["input"] = "synthetic";
  }
  return j;
}

StageBenchResult summarizeBench(const Backend& backend, const std::string& stage, bool wall, int width,
                                int height, std::vector<double> samples) {
  StageBenchResult r;
  r.stage = stage;
  r.backend = toString(backend.info().backend);
  r.device = backend.info().name;
  r.timing = wall ? "wall" : "device";
  r.width = width;
  r.height = height;
  r.frames = static_cast<int>(samples.size());
  std::tie(r.medianMs, r.p90Ms) = medianP90(std::move(samples));
  r.mpixPerS = r.medianMs > 0 ? width * static_cast<double>(height) / (r.medianMs * 1000.0) : 0.0;
  return r;
}

namespace {

void validateConfig(const StageBenchConfig& cfg) {
  require(cfg.frames >= 1, ErrorCode::InvalidArgument, "bench", "--frames must be at least 1");
  require(cfg.warmup >= 0, ErrorCode::InvalidArgument, "bench", "--warmup must be >= 0");
  require(cfg.framesInFlight >= 1, ErrorCode::InvalidArgument, "bench",
          "frames in flight must be at least 1");
  require(cfg.width > 0 && cfg.height > 0, ErrorCode::InvalidArgument, "bench", "size must be positive");
}

}  // namespace

StageBenchResult benchStage(Backend& backend, const StageBenchConfig& cfg) {
  const BenchEntry& bench = findBench(cfg.stage);
  validateConfig(cfg);
  SyntheticBenchInputs inputs;
  return runBenchCase(backend, bench.build({cfg.width, cfg.height, &cfg.params, &inputs}), cfg);
}

StageBenchResult runBenchCase(Backend& backend, BenchCase c, const StageBenchConfig& cfg,
                              std::vector<std::map<std::string, Image>> frameInputs) {
  validateConfig(cfg);
  if (frameInputs.empty()) frameInputs.push_back(std::move(c.inputs));
  const io::Json params = stagesParamsJson(c.stages);
  PipelineOptions opt;
  opt.inputs.clear();
  for (const auto& [name, img] : frameInputs.front()) opt.inputs.push_back({name, img.channels()});
  opt.framesInFlight = cfg.framesInFlight;
  opt.warmupFrames = cfg.warmup;
  opt.readback = c.readback;
  if (cfg.wall) opt.readback.insert(opt.readback.end(), c.wallReadback.begin(), c.wallReadback.end());
  Pipeline p(backend, cfg.width, cfg.height, opt);
  for (auto& stage : c.stages) p.add(std::move(stage));

  std::vector<double> samples;
  const auto record = [&](const FrameResult& r) {
    if (r.frame < static_cast<std::uint64_t>(cfg.warmup)) return;
    if (cfg.wall) {
      samples.push_back(r.latencyMs);
      return;
    }
    double ms = 0;
    for (const auto& t : r.stageTimes) {
      if (std::find(c.timed.begin(), c.timed.end(), t.label) != c.timed.end()) ms += t.ms;
    }
    samples.push_back(ms);
  };
  FramesInFlight<int> frames(cfg.framesInFlight, [&](int&, FrameResult& r) { record(r); });
  for (int i = 0; i < cfg.warmup + cfg.frames; ++i) frames.submit(p, frameInputs[i % frameInputs.size()], i);
  frames.drain(p);
  StageBenchResult r =
      summarizeBench(backend, cfg.stage, cfg.wall, cfg.width, cfg.height, std::move(samples));
  r.warmup = cfg.warmup;
  r.framesInFlight = cfg.framesInFlight;
  r.params = params;
  return r;
}

}  // namespace strand::eval
