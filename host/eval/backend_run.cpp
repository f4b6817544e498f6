#include "strand/eval/backend_run.hpp"

#include <algorithm>
#include <chrono>

#include "strand/error.hpp"
#include "strand/eval/stage_bench.hpp"
#include "strand/frames_in_flight.hpp"
#include "strand/pipeline.hpp"

namespace strand::eval {
namespace {

double seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

struct Tag {
  std::size_t index = 0;
};

// Streams the inputs of each frame through pipeline (2 in flight) and
// records the timed frames' stage times and latencies into run.
void stream(Pipeline& pipeline, const std::vector<std::map<std::string, Image>>& inputs, int warmup,
            const FrameOutputs& onFrame, BackendRun& run) {
  require(warmup >= 0, ErrorCode::InvalidArgument, "warm-up frames", "must be >= 0");
  require(static_cast<int>(inputs.size()) > warmup, ErrorCode::InvalidArgument, "frames",
          "need more frames (" + std::to_string(inputs.size()) + ") than warm-up frames (" +
              std::to_string(warmup) + ")");
  double firstTimed = 0;
  FramesInFlight<Tag> inFlight(2, [&](Tag& t, FrameResult& r) {
    if (onFrame) onFrame(t.index, r.outputs);
    if (static_cast<int>(t.index) < warmup) return;
    if (run.stageNames.empty()) {
      for (const Timing& s : r.stageTimes) run.stageNames.push_back(s.label);
      run.stageMs.resize(run.stageNames.size());
    }
    for (std::size_t s = 0; s < r.stageTimes.size() && s < run.stageMs.size(); ++s)
      run.stageMs[s].push_back(r.stageTimes[s].ms);
    run.latencyMs.push_back(r.latencyMs);
    ++run.frames;
    if (t.index + 1 == inputs.size()) run.outputs = std::move(r.outputs);
  });
  for (std::size_t i = 0; i < inputs.size(); ++i) {
    if (static_cast<int>(i) == warmup) firstTimed = seconds();
    inFlight.submit(pipeline, inputs[i], {i});
  }
  inFlight.drain(pipeline);
  run.wallSeconds = seconds() - firstTimed;
}

BackendRun startRun(Backend& backend, const Image& first) {
  BackendRun run;
  run.backend = toString(backend.kind());
  run.device = backend.info().name;
  run.width = first.width();
  run.height = first.height();
  return run;
}

double median(const std::vector<double>& v) {
  return v.empty() ? 0.0 : medianP90(v).first;
}

}  // namespace

double BackendRun::medianStageMs(std::size_t stage) const {
  return stage < stageMs.size() ? median(stageMs[stage]) : 0.0;
}
double BackendRun::medianLatencyMs() const {
  return median(latencyMs);
}
double BackendRun::p90LatencyMs() const {
  return latencyMs.empty() ? 0.0 : medianP90(latencyMs).second;
}
double BackendRun::framesPerSecond() const {
  return wallSeconds > 0 ? frames / wallSeconds : 0.0;
}

io::Json BackendRun::toJson() const {
  io::Json j;
  j["backend"] = backend;
  j["device"] = device;
  j["width"] = width;
  j["height"] = height;
  j["frames"] = frames;
  io::Json stages = io::Json::object();
  for (std::size_t s = 0; s < stageNames.size(); ++s) stages[stageNames[s]] = io::jsonFloat(medianStageMs(s));
  j["stage_median_ms"] = std::move(stages);
  j["latency_median_ms"] = io::jsonFloat(medianLatencyMs());
  j["latency_p90_ms"] = io::jsonFloat(p90LatencyMs());
  j["fps"] = io::jsonFloat(framesPerSecond());
  io::Json series = io::Json::object();
  series["latency_ms"] = latencyMs;
  for (std::size_t s = 0; s < stageNames.size(); ++s) series[stageNames[s] + "_ms"] = stageMs[s];
  j["series"] = std::move(series);
  return j;
}

BackendRun runSegmentation(Backend& backend, const std::vector<Image>& frames, const FrangiParams& frangi,
                           const std::optional<BlurParams>& blur, int warmup, const FrameOutputs& onFrame) {
  require(!frames.empty(), ErrorCode::InvalidArgument, "segmentation", "no frames");
  BackendRun run = startRun(backend, frames.front());
  frangi.validate(run.width, run.height);
  if (blur) blur->validate(run.width, run.height);
  PipelineOptions options;
  options.framesInFlight = 2;
  options.warmupFrames = warmup;
  options.readback = {"vesselness", "direction"};
  if (blur) options.readback.push_back("blurred_direction");
  Pipeline pipeline(backend, run.width, run.height, options);
  pipeline.add(makeFrangiStage(frangi));
  if (blur) pipeline.add(makeDirectionalBlurStage(*blur));
  std::vector<std::map<std::string, Image>> inputs;
  for (const Image& f : frames) inputs.push_back({{"image", f}});
  stream(pipeline, inputs, warmup, onFrame, run);
  run.lastFrame = frames.back();
  return run;
}

BackendRun runFlow(Backend& backend, const std::vector<FramePair>& pairs, const FlowParams& flow, int warmup,
                   const FrameOutputs& onFrame) {
  require(!pairs.empty(), ErrorCode::InvalidArgument, "flow", "no frame pairs");
  BackendRun run = startRun(backend, pairs.front().first);
  flow.validate(run.width, run.height);
  PipelineOptions options;
  options.inputs = {{"previous", 1}, {"image", 1}};
  options.framesInFlight = 2;
  options.warmupFrames = warmup;
  options.readback = {"flow"};
  Pipeline pipeline(backend, run.width, run.height, options);
  pipeline.add(makeOpticalFlowStage(flow));
  std::vector<std::map<std::string, Image>> inputs;
  for (const auto& [previous, next] : pairs) inputs.push_back({{"previous", previous}, {"image", next}});
  stream(pipeline, inputs, warmup, onFrame, run);
  run.lastFrame = pairs.back().second;
  return run;
}

}  // namespace strand::eval
