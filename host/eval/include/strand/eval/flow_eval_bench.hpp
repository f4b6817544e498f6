// `strand bench flow`: the Brox optical-flow stage timed on a synthetic pair
// (the suture scene and the same scene moved by (1.3, -0.7) px), with the
// same result fields as the other benchmark stages (stage_bench.hpp).
#pragma once

#include "strand/backend.hpp"
#include "strand/eval/stage_bench.hpp"
#include "strand/optical_flow.hpp"

namespace strand::eval {

// Default FlowParams; cfg.frames, cfg.warmup, cfg.wall, size as for the
// other stages.
StageBenchResult benchFlowStage(Backend& backend, const StageBenchConfig& cfg, const FlowParams& params = {});

}  // namespace strand::eval
