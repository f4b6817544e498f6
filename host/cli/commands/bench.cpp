// strand bench STAGE --backend B --size WxH [stage options] [--frames N] [--in-flight N] [--wall] --json
// STAGE is one of the stage registry's benchmarks.
#include <cstdio>

#include "strand/cli/commands.hpp"
#include "strand/error.hpp"
#include "strand/eval/stage_bench.hpp"
#include "strand/io/json.hpp"
#include "strand/stage_registry.hpp"

namespace strand::cli {

int cmdBench(int argc, char** argv) {
  Args args(argc, argv, 2,
            merge({kBackendOptions, kFrangiOptions, kFlowOptions, {"size", "frames", "warmup", "in-flight"}}),
            merge({kFrangiFlags, {"json", "wall"}}));
  require(args.positional().size() == 1, ErrorCode::InvalidArgument, "bench",
          "expected one STAGE (" + benchNames(", ") + ")");
  eval::StageBenchConfig cfg;
  cfg.stage = args.positional()[0];
  std::tie(cfg.width, cfg.height) = parseSize(args.value("size", "640x480"));
  cfg.frames = args.integer("frames", 30);
  cfg.warmup = args.integer("warmup", 3);
  require(cfg.warmup >= 0, ErrorCode::InvalidArgument, "--warmup", "must be >= 0");
  cfg.framesInFlight = args.integer("in-flight", 1);
  require(cfg.framesInFlight >= 1, ErrorCode::InvalidArgument, "--in-flight", "must be at least 1");
  cfg.wall = args.flag("wall");
  cfg.params["frangi"] = frangiFromArgs(args);
  if (auto b = blurFromArgs(args)) cfg.params["directional_blur"] = *b;
  cfg.params["optical_flow"] = flowFromArgs(args);
  auto backend = backendFromArgs(args);
  const eval::StageBenchResult r = eval::benchStage(*backend, cfg);
  if (args.flag("json")) {
    std::printf("%s\n", io::dumpJson(r.toJson()).c_str());
  } else {
    std::printf("%s on %s (%s), %dx%d: median %.3f ms, p90 %.3f ms, %.1f Mpix/s (%s time, %d frames)\n",
                r.stage.c_str(), r.backend.c_str(), r.device.c_str(), r.width, r.height, r.medianMs, r.p90Ms,
                r.mpixPerS, r.timing.c_str(), r.frames);
  }
  return 0;
}

}  // namespace strand::cli
