// strand bench STAGE --backend B --size WxH [stage options] [--frames N] [--in-flight N] [--wall] --json
// strand bench STAGE --input INPUT ...       the stage on the user's frames
// strand bench pipeline --input VIDEO [--stage S] ...   end to end: decode, upload, stages, readback
// STAGE is one of the stage registry's benchmarks.
#include <algorithm>
#include <cstdio>

#include "strand/cli/commands.hpp"
#include "strand/error.hpp"
#include "strand/eval/frame_bench_inputs.hpp"
#include "strand/eval/pipeline_bench.hpp"
#include "strand/eval/stage_bench.hpp"
#include "strand/io/json.hpp"
#include "strand/stage_registry.hpp"

namespace strand::cli {
namespace {

// `strand bench pipeline` times the stages of this benchmark end to end.
constexpr const char* kPipeline = "pipeline";

struct BenchArgs {
  std::optional<std::string> stage, size, input, pipelineStage;
  int frames = eval::StageBenchConfig{}.frames, warmup = eval::StageBenchConfig{}.warmup;
  std::optional<int> inFlight;
  int channel = -1;
  bool wall = false, json = false;
  DeviceRequest device;
  FrangiOptions frangi;
  BlurOptions blur;
  FlowOptions flow;
};

StageParamSet stageParams(const BenchArgs& args) {
  StageParamSet params;
  params["frangi"] = args.frangi.params();
  if (auto b = args.blur.params()) params["directional_blur"] = *b;
  params["optical_flow"] = args.flow.params();
  return params;
}

void printStageResult(const eval::StageBenchResult& r, bool json) {
  if (json) {
    std::printf("%s\n", io::dumpJson(r.toJson()).c_str());
    return;
  }
  std::printf("%s on %s (%s), %dx%d: median %.3f ms, p90 %.3f ms, %.1f Mpix/s (%s time, %d frames",
              r.stage.c_str(), r.backend.c_str(), r.device.c_str(), r.width, r.height, r.medianMs, r.p90Ms,
              r.mpixPerS, r.timing.c_str(), r.frames);
  if (!r.input.empty())
    std::printf(" of %s, %s, %d distinct", r.input.c_str(), r.inputKind.c_str(), r.inputFrames);
  std::printf(")\n");
}

int runPipelineBench(const BenchArgs& args) {
  require(args.input.has_value(), ErrorCode::InvalidArgument, "bench pipeline",
          "needs --input VIDEO (a video, folder, glob or camera:N)");
  require(!args.size, ErrorCode::InvalidArgument, "--size", "bench pipeline runs at the size of --input");
  require(!args.wall, ErrorCode::InvalidArgument, "--wall",
          "bench pipeline reports both the end-to-end and the device figures");
  eval::PipelineBenchConfig cfg;
  cfg.stage = args.pipelineStage.value_or(cfg.stage);
  findBench(cfg.stage);  // an unknown --stage before the backend opens
  cfg.input = *args.input;
  cfg.grey.channel = args.channel;
  cfg.frames = args.frames;
  cfg.warmup = args.warmup;
  cfg.framesInFlight = args.inFlight.value_or(cfg.framesInFlight);
  cfg.params = stageParams(args);
  auto backend = openBackend(args.device);
  const eval::PipelineBenchResult r = eval::benchPipeline(*backend, cfg);
  if (args.json) {
    std::printf("%s\n", io::dumpJson(r.toJson()).c_str());
    return 0;
  }
  std::string stages;
  for (const auto& s : r.stages) stages += (stages.empty() ? "" : " + ") + s;
  std::printf("pipeline %s (%s) on %s (%s), %s %dx%d, %d frames, %d in flight:\n", r.stage.c_str(),
              stages.c_str(), r.backend.c_str(), r.device.c_str(), r.input.c_str(), r.width, r.height,
              r.frames, r.framesInFlight);
  std::printf("  end to end: %.1f fps (%.3f ms/frame), latency median %.3f ms, p90 %.3f ms\n", r.fps,
              r.frameMs, r.latencyMedianMs, r.latencyP90Ms);
  std::printf("  device:     %.1f fps (median %.3f ms/frame, p90 %.3f ms)", r.deviceFps, r.deviceMedianMs,
              r.deviceP90Ms);
  for (const auto& [label, ms] : r.stageMedianMs) std::printf(", %s %.3f ms", label.c_str(), ms);
  std::printf(
      "\n  decode:     median %.3f ms/frame on the decode thread, p90 %.3f ms; waited %.3f ms/frame\n",
      r.decodeMedianMs, r.decodeP90Ms, r.decodeWaitMedianMs);
  return 0;
}

int runBench(const BenchArgs& args) {
  require(args.stage.has_value(), ErrorCode::InvalidArgument, "bench",
          "expected one STAGE (" + benchNames(", ") + ", or pipeline)");
  if (*args.stage == kPipeline) return runPipelineBench(args);
  require(!args.pipelineStage, ErrorCode::InvalidArgument, "--stage",
          "chooses the stages of bench pipeline; for one stage give STAGE");
  eval::StageBenchConfig cfg;
  cfg.stage = *args.stage;
  const BenchEntry& bench = findBench(cfg.stage);
  require(!(args.size && args.input), ErrorCode::InvalidArgument, "--size",
          "the size comes from --input; give one of them");
  std::tie(cfg.width, cfg.height) = parseSize(args.size.value_or("640x480"));
  cfg.frames = args.frames;
  cfg.warmup = args.warmup;
  require(cfg.warmup >= 0, ErrorCode::InvalidArgument, "--warmup", "must be >= 0");
  cfg.framesInFlight = args.inFlight.value_or(cfg.framesInFlight);
  require(cfg.framesInFlight >= 1, ErrorCode::InvalidArgument, "--in-flight", "must be at least 1");
  cfg.wall = args.wall;
  cfg.params = stageParams(args);
  if (!args.input) {
    auto backend = openBackend(args.device);
    printStageResult(eval::benchStage(*backend, cfg), args.json);
    return 0;
  }
  require(cfg.frames >= 1, ErrorCode::InvalidArgument, "--frames", "must be at least 1");
  // A benchmark that cannot take frames says so before anything is read.
  eval::FrameBenchInputs probe(cfg.stage);
  const Image frame(16, 16, 1);
  probe.setFrames(nullptr, frame);
  bench.build({frame.width(), frame.height(), nullptr, &probe});
  // Pair benchmarks (flow) read one frame more; at most kMaxBenchFrames are held.
  const int wanted = std::min(cfg.warmup + cfg.frames + (probe.wantsPairs() ? 1 : 0), eval::kMaxBenchFrames);
  io::GreyOptions grey;
  grey.channel = args.channel;
  const eval::BenchFrames frames = eval::readBenchFrames(*args.input, wanted, grey);
  auto backend = openBackend(args.device);
  printStageResult(eval::benchStageOnFrames(*backend, cfg, frames), args.json);
  return 0;
}

}  // namespace

Command addBench(CLI::App& strand) {
  CLI::App* app = strand.add_subcommand(
      "bench", "time one stage benchmark on a synthetic input or on --input frames (STAGE: " + benchNames() +
                   "), or a video end to end (pipeline)");
  auto args = std::make_shared<BenchArgs>();
  addText(
      *app, "STAGE", args->stage,
      "one of " + benchNames() +
          " (strand info lists each stage's benchmarks), or pipeline: --input end to end (decode, upload, "
          "the --stage benchmark's stages, readback)")
      ->type_name("");
  addBackendOptions(*app, args->device);
  addText(*app, "--size", args->size, "synthetic input width x height (default 640x480)")->type_name("WxH");
  addText(*app, "--input", args->input,
          "time on these frames instead (image, folder, glob, video, camera:N; grey as strand frangi reads "
          "them; flow takes consecutive pairs); the stereo benchmarks cannot take frames")
      ->type_name("INPUT");
  addChannelOption(*app, args->channel);
  addMaxPixelsOption(*app);
  addText(*app, "--stage", args->pipelineStage,
          "bench pipeline: the benchmark whose stages run (frangi, blur, segment, flow; default segment: "
          "Frangi + blur, as strand frangi --blur)")
      ->type_name("STAGE");
  addInt(*app, "--frames", args->frames, "timed frames (bench pipeline: at most, the input may end first)")
      ->type_name("N");
  addInt(*app, "--warmup", args->warmup, "untimed frames first")->type_name("N");
  addInt(*app, "--in-flight", args->inFlight,
         "frames submitted before the oldest is waited for (default 1; bench pipeline 2, as strand frangi)")
      ->type_name("N");
  app->add_flag("--wall", args->wall,
                "time submit-to-results per frame (upload and read-back included), not the stage timers");
  app->add_flag("--json", args->json, "print the result as one JSON line");
  // Each stage's benchmark takes its stage's parameters (the flow one its defaults unless given).
  addFrangiOptions(*app, args->frangi);
  addBlurOptions(*app, args->blur);
  addFlowOptions(*app, args->flow);
  return {app, [args] { return runBench(*args); }};
}

}  // namespace strand::cli
