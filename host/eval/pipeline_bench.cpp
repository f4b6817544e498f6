#include "strand/eval/pipeline_bench.hpp"

#include <algorithm>
#include <chrono>
#include <memory>
#include <optional>

#include "strand/error.hpp"
#include "strand/eval/frame_bench_inputs.hpp"
#include "strand/eval/stage_bench.hpp"
#include "strand/eval/stage_params_json.hpp"
#include "strand/frames_in_flight.hpp"
#include "strand/io/frame_source.hpp"
#include "strand/io/prefetch_source.hpp"
#include "strand/pipeline.hpp"

namespace strand::eval {
namespace {

using Clock = std::chrono::steady_clock;

double msSince(Clock::time_point t0, Clock::time_point t1) {
  return std::chrono::duration<double, std::milli>(t1 - t0).count();
}

// Times each frame the wrapped source decodes. Runs on the PrefetchSource
// thread; `ms` is read only after that thread has been joined.
class DecodeTimer final : public io::FrameSource {
 public:
  DecodeTimer(std::unique_ptr<io::FrameSource> source, std::vector<double>& ms)
      : io::FrameSource(source->info()), source_(std::move(source)), ms_(ms) {}
  std::optional<io::Frame> next() override {
    const auto t0 = Clock::now();
    auto frame = source_->next();
    if (frame) ms_.push_back(msSince(t0, Clock::now()));
    return frame;
  }

 private:
  std::unique_ptr<io::FrameSource> source_;
  std::vector<double>& ms_;
};

// One frame in flight.
struct Submitted {
  int frame = 0;              // 0-based position in the run
  Clock::time_point decoded;  // when the decoder handed it over
};

}  // namespace

io::Json PipelineBenchResult::toJson() const {
  io::Json j;
  j["record"] = "pipeline";
  j["stage"] = stage;
  j["stages"] = stages;
  j["readback"] = readback;
  j["backend"] = backend;
  j["device"] = device;
  j["input"] = input;
  j["input_kind"] = inputKind;
  j["width"] = width;
  j["height"] = height;
  j["frames"] = frames;
  j["warmup"] = warmup;
  j["frames_in_flight"] = framesInFlight;
  j["seconds"] = seconds;
  j["fps"] = fps;
  j["frame_ms"] = frameMs;
  j["latency_median_ms"] = latencyMedianMs;
  j["latency_p90_ms"] = latencyP90Ms;
  j["decode_median_ms"] = decodeMedianMs;
  j["decode_p90_ms"] = decodeP90Ms;
  j["decode_wait_median_ms"] = decodeWaitMedianMs;
  j["device_median_ms"] = deviceMedianMs;
  j["device_p90_ms"] = deviceP90Ms;
  j["device_fps"] = deviceFps;
  j["stage_median_ms"] = stageMedianMs;
  j["params"] = params;
  return j;
}

PipelineBenchResult benchPipeline(Backend& backend, const PipelineBenchConfig& cfg) {
  const BenchEntry& bench = findBench(cfg.stage);
  require(cfg.frames >= 1, ErrorCode::InvalidArgument, "--frames", "must be at least 1");
  require(cfg.warmup >= 0, ErrorCode::InvalidArgument, "--warmup", "must be >= 0");
  require(cfg.framesInFlight >= 1, ErrorCode::InvalidArgument, "--in-flight", "must be at least 1");

  // Decoding on its own thread, as every sequence command does, with each
  // frame's decode timed on that thread.
  io::SourceOptions sourceOptions;
  sourceOptions.range = cfg.range;
  sourceOptions.queueCapacity = 0;
  std::vector<double> decodeMs;
  auto opened = io::openSource(cfg.input, sourceOptions);
  const std::string inputKind = io::toString(opened->info().kind);
  auto source =
      std::make_unique<io::PrefetchSource>(std::make_unique<DecodeTimer>(std::move(opened), decodeMs),
                                           std::max(io::kDefaultQueueCapacity, cfg.framesInFlight));

  FrameBenchInputs inputs(cfg.stage);
  PipelineBenchResult r;
  std::unique_ptr<Pipeline> pipeline;  // sized on the first frame
  std::optional<Image> previous;       // pair benchmarks: the frame before
  std::vector<double> latency, device, wait;
  std::map<std::string, std::vector<double>> perStage;
  const int total = cfg.warmup + cfg.frames;
  int submitted = 0, done = 0;
  Clock::time_point start = Clock::now(), last = start;
  FramesInFlight<Submitted> inFlight(cfg.framesInFlight, [&](Submitted& s, FrameResult& fr) {
    const auto now = Clock::now();
    ++done;
    last = now;
    if (s.frame < cfg.warmup) {
      start = now;  // the timed run starts when the last warm-up frame is back
      return;
    }
    latency.push_back(msSince(s.decoded, now));
    double ms = 0;
    for (const auto& t : fr.stageTimes) {
      ms += t.ms;
      perStage[t.label].push_back(t.ms);
    }
    device.push_back(ms);
  });
  BenchRequest request{0, 0, &cfg.params, &inputs};
  while (submitted < total) {
    const auto asked = Clock::now();
    auto frame = source->next();
    const auto decoded = Clock::now();
    if (!frame) break;
    Image grey = frame->grey(cfg.grey);
    if (!pipeline) {
      request.width = grey.width();
      request.height = grey.height();
      inputs.setFrames(nullptr, grey);
      BenchCase c = bench.build(request);
      PipelineOptions options;
      options.inputs.clear();
      for (const auto& [name, img] : c.inputs) options.inputs.push_back({name, img.channels()});
      options.framesInFlight = cfg.framesInFlight;
      options.warmupFrames = cfg.warmup;
      options.readback = c.readback;
      r.params = stagesParamsJson(c.stages);
      for (const auto& s : c.stages) r.stages.push_back(s->name());
      r.readback = c.readback;
      r.width = grey.width();
      r.height = grey.height();
      pipeline = std::make_unique<Pipeline>(backend, r.width, r.height, options);
      for (auto& s : c.stages) pipeline->add(std::move(s));
      if (inputs.wantsPairs()) {  // the first frame only starts the first pair
        previous = std::move(grey);
        continue;
      }
    }
    // The benchmark names its ports: it builds this frame's inputs (the
    // stages it makes with them are dropped; they cost microseconds).
    inputs.setFrames(previous ? &*previous : nullptr, grey);
    std::map<std::string, Image> frameInputs = bench.build(request).inputs;
    if (submitted >= cfg.warmup) wait.push_back(msSince(asked, decoded));
    if (submitted == 0 && cfg.warmup == 0) start = Clock::now();  // no warm-up: timed from the first submit
    inFlight.submit(*pipeline, frameInputs, {submitted, decoded});
    ++submitted;
    if (previous) previous = std::move(grey);
  }
  if (pipeline) inFlight.drain(*pipeline);
  source.reset();  // joins the decode thread: decodeMs is complete
  require(pipeline != nullptr, ErrorCode::Io, cfg.input, "no frames in " + cfg.range.describe());
  require(submitted > cfg.warmup, ErrorCode::InvalidArgument, cfg.input,
          std::to_string(submitted) + (inputs.wantsPairs() ? " frame pairs" : " frames") +
              " in the input leave none to time after --warmup " + std::to_string(cfg.warmup));

  r.stage = cfg.stage;
  r.backend = toString(backend.info().backend);
  r.device = backend.info().name;
  r.input = cfg.input;
  r.inputKind = inputKind;
  r.frames = static_cast<int>(latency.size());
  r.warmup = cfg.warmup;
  r.framesInFlight = cfg.framesInFlight;
  r.seconds = msSince(start, last) / 1000.0;
  r.fps = r.seconds > 0 ? r.frames / r.seconds : 0.0;
  r.frameMs = r.fps > 0 ? 1000.0 / r.fps : 0.0;
  std::tie(r.latencyMedianMs, r.latencyP90Ms) = medianP90(latency);
  // Decode times of the frames that were timed (the decoder may have read
  // ahead of the last one; pairs: their second frames).
  const std::size_t first = static_cast<std::size_t>(cfg.warmup) + (inputs.wantsPairs() ? 1 : 0);
  const std::size_t end = std::min(decodeMs.size(), first + static_cast<std::size_t>(r.frames));
  if (first < end) {
    std::tie(r.decodeMedianMs, r.decodeP90Ms) =
        medianP90(std::vector<double>(decodeMs.begin() + static_cast<std::ptrdiff_t>(first),
                                      decodeMs.begin() + static_cast<std::ptrdiff_t>(end)));
  }
  r.decodeWaitMedianMs = medianP90(wait).first;
  std::tie(r.deviceMedianMs, r.deviceP90Ms) = medianP90(device);
  r.deviceFps = r.deviceMedianMs > 0 ? 1000.0 / r.deviceMedianMs : 0.0;
  for (auto& [label, ms] : perStage) r.stageMedianMs[label] = medianP90(ms).first;
  return r;
}

}  // namespace strand::eval
