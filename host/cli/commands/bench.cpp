// strand bench STAGE --backend B --size WxH [stage options] [--frames N] [--in-flight N] [--wall] --json
// STAGE is one of the stage registry's benchmarks.
#include <cstdio>

#include "strand/cli/commands.hpp"
#include "strand/error.hpp"
#include "strand/eval/stage_bench.hpp"
#include "strand/io/json.hpp"
#include "strand/stage_registry.hpp"

namespace strand::cli {
namespace {

struct BenchArgs {
  std::optional<std::string> stage;
  std::string size = "640x480";
  int frames = eval::StageBenchConfig{}.frames, warmup = eval::StageBenchConfig{}.warmup,
      inFlight = eval::StageBenchConfig{}.framesInFlight;
  bool wall = false, json = false;
  DeviceRequest device;
  FrangiOptions frangi;
  BlurOptions blur;
  FlowOptions flow;
};

int runBench(const BenchArgs& args) {
  require(args.stage.has_value(), ErrorCode::InvalidArgument, "bench",
          "expected one STAGE (" + benchNames(", ") + ")");
  eval::StageBenchConfig cfg;
  cfg.stage = *args.stage;
  std::tie(cfg.width, cfg.height) = parseSize(args.size);
  cfg.frames = args.frames;
  cfg.warmup = args.warmup;
  require(cfg.warmup >= 0, ErrorCode::InvalidArgument, "--warmup", "must be >= 0");
  cfg.framesInFlight = args.inFlight;
  require(cfg.framesInFlight >= 1, ErrorCode::InvalidArgument, "--in-flight", "must be at least 1");
  cfg.wall = args.wall;
  cfg.params["frangi"] = args.frangi.params();
  if (auto b = args.blur.params()) cfg.params["directional_blur"] = *b;
  cfg.params["optical_flow"] = args.flow.params();
  auto backend = openBackend(args.device);
  const eval::StageBenchResult r = eval::benchStage(*backend, cfg);
  if (args.json) {
    std::printf("%s\n", io::dumpJson(r.toJson()).c_str());
  } else {
    std::printf("%s on %s (%s), %dx%d: median %.3f ms, p90 %.3f ms, %.1f Mpix/s (%s time, %d frames)\n",
                r.stage.c_str(), r.backend.c_str(), r.device.c_str(), r.width, r.height, r.medianMs, r.p90Ms,
                r.mpixPerS, r.timing.c_str(), r.frames);
  }
  return 0;
}

}  // namespace

Command addBench(CLI::App& strand) {
  CLI::App* app = strand.add_subcommand(
      "bench", "time one stage benchmark on a synthetic input (STAGE: " + benchNames() + ")");
  auto args = std::make_shared<BenchArgs>();
  addText(*app, "STAGE", args->stage,
          "one of " + benchNames() + " (strand info lists each stage's benchmarks)")
      ->type_name("");
  addBackendOptions(*app, args->device);
  addText(*app, "--size", args->size, "input width x height")->type_name("WxH");
  addInt(*app, "--frames", args->frames, "timed frames")->type_name("N");
  addInt(*app, "--warmup", args->warmup, "untimed frames first")->type_name("N");
  addInt(*app, "--in-flight", args->inFlight, "frames submitted before the oldest is waited for")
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
