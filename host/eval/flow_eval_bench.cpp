#include "strand/eval/flow_eval_bench.hpp"

#include "strand/error.hpp"
#include "strand/eval/flow_eval_synthetic.hpp"
#include "strand/pipeline.hpp"

namespace strand::eval {

StageBenchResult benchFlowStage(Backend& backend, const StageBenchConfig& cfg, const FlowParams& params) {
  require(cfg.frames >= 1, ErrorCode::InvalidArgument, "bench", "--frames must be at least 1");
  params.validate(cfg.width, cfg.height);
  // A known sub-pixel motion, so the work is that of a real pair (the
  // solver's cost does not depend on the content, but a zero flow would let
  // a broken stage look fast).
  const auto motion = [](double x, double y, double* ox, double* oy) {
    *ox = x + 1.3;
    *oy = y - 0.7;
  };
  const SyntheticFlowPair pair = makeWarpedPair(cfg.width, cfg.height, motion, 11, 8);
  PipelineOptions opt;
  opt.inputs = {{"previous", 1}, {"image", 1}};
  // One frame at a time, as the other stages: two in flight on the cpu
  // backend would share the cores and each timer would count both.
  opt.framesInFlight = 1;
  opt.warmupFrames = cfg.warmup;
  opt.readback = {"flow"};
  Pipeline p(backend, cfg.width, cfg.height, opt);
  p.add(makeOpticalFlowStage(params));
  std::vector<double> samples;
  const int total = cfg.warmup + cfg.frames;
  for (int i = 0; i < total; ++i) {
    const FrameResult r = p.wait(p.submit({{"previous", pair.frame1}, {"image", pair.frame2}}));
    if (r.frame < static_cast<std::uint64_t>(cfg.warmup)) continue;
    double ms = 0;
    for (const auto& t : r.stageTimes) {
      if (t.label == "optical_flow") ms += t.ms;
    }
    samples.push_back(cfg.wall ? r.latencyMs : ms);
  }
  return summarizeBench(backend, "flow", cfg.wall, cfg.width, cfg.height, std::move(samples));
}

}  // namespace strand::eval
