#include "strand/eval/stage_bench.hpp"

#include <algorithm>
#include <chrono>

#include "strand/error.hpp"
#include "strand/eval/flow_eval_bench.hpp"
#include "strand/eval/stereo_stage_bench.hpp"
#include "strand/eval/synthetic_scene.hpp"
#include "strand/io/convert.hpp"
#include "strand/pipeline.hpp"
#include "strand/stages.hpp"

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

StageBenchResult benchStage(Backend& backend, const StageBenchConfig& cfg) {
  if (isStereoBenchStage(cfg.stage))
    return benchStereoStage(backend, cfg);                       // remap, project, deproject, reproject
  if (cfg.stage == "flow") return benchFlowStage(backend, cfg);  // Brox optical flow, default FlowParams
  require(cfg.stage == "frangi" || cfg.stage == "blur" || cfg.stage == "segment", ErrorCode::InvalidArgument,
          "bench",
          "unknown stage '" + cfg.stage +
              "' (expected frangi, blur, segment, flow, remap, project, deproject or reproject)");
  require(cfg.frames >= 1, ErrorCode::InvalidArgument, "bench", "--frames must be at least 1");
  const Image frame = io::toGrey(makeSutureScene(cfg.width, cfg.height, 11));
  PipelineOptions opt;
  // One frame at a time: with two in flight the cpu backend (and PoCL) run two
  // frames on the same cores and each frame's timer counts the other's work.
  opt.framesInFlight = 1;
  opt.warmupFrames = cfg.warmup;
  const bool withBlur = cfg.stage != "frangi";
  opt.readback = {withBlur ? "blurred_direction" : "vesselness"};
  if (cfg.wall) opt.readback.push_back("direction");
  Pipeline p(backend, cfg.width, cfg.height, opt);
  p.add(makeFrangiStage(cfg.frangi));
  if (withBlur) p.add(makeDirectionalBlurStage(cfg.blur));

  std::vector<double> samples;
  const int total = cfg.warmup + cfg.frames;
  auto record = [&](const FrameResult& r) {
    if (r.frame < static_cast<std::uint64_t>(cfg.warmup)) return;
    if (cfg.wall) {
      samples.push_back(r.latencyMs);
      return;
    }
    double ms = 0;
    for (const auto& t : r.stageTimes) {
      if (cfg.stage == "segment" || (cfg.stage == "frangi" && t.label == "frangi") ||
          (cfg.stage == "blur" && t.label == "directional_blur")) {
        ms += t.ms;
      }
    }
    samples.push_back(ms);
  };
  for (int i = 0; i < total; ++i) record(p.wait(p.submit(frame)));
  return summarizeBench(backend, cfg.stage, cfg.wall, cfg.width, cfg.height, std::move(samples));
}

}  // namespace strand::eval
