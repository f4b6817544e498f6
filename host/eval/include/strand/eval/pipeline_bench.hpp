// End-to-end throughput of a video through the engine, as `strand frangi`
// runs a sequence (`strand bench pipeline --input VIDEO`): frames decoded on
// the PrefetchSource thread, converted to grey, uploaded, the benchmark's
// stages (default: Frangi + blur, "segment"), its ports read back, with
// FramesInFlight keeping `framesInFlight` frames submitted. Next to the
// end-to-end figures it reports the device-only figure of the same run (the
// stage timers), so the overhead of decoding, upload and readback shows.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "strand/backend.hpp"
#include "strand/io/convert.hpp"
#include "strand/io/frame_range.hpp"
#include "strand/io/json.hpp"
#include "strand/stage_registry.hpp"

namespace strand::eval {

struct PipelineBenchConfig {
  // A benchmark of the registry that takes frames (frangi, blur, segment,
  // flow); it gives the stages and the ports read back.
  std::string stage = "segment";
  std::string input;     // an INPUT string (strand/io/input.hpp)
  io::FrameRange range;  // which frames of the input
  io::GreyOptions grey;
  int frames = 30;  // timed frames at most; the input may end first
  int warmup = 3;   // frames run first and left out of every figure
  int framesInFlight = 2;
  StageParamSet params;  // per stage name; a missing stage runs with its defaults
};

struct PipelineBenchResult {
  std::string stage, backend, device, input, inputKind;
  std::vector<std::string> stages, readback;
  int width = 0, height = 0, frames = 0, warmup = 0, framesInFlight = 0;
  // End to end, over the timed frames: fps from the wall time between the
  // last warm-up result and the last result; frameMs = 1000 / fps; latency
  // from a frame leaving the decoder to its results being back.
  double seconds = 0, fps = 0, frameMs = 0, latencyMedianMs = 0, latencyP90Ms = 0;
  // Decoding one frame on the decode thread, and the consumer's wait for it.
  double decodeMedianMs = 0, decodeP90Ms = 0, decodeWaitMedianMs = 0;
  // Device only: the sum of the stage timers per frame, and each stage's median.
  double deviceMedianMs = 0, deviceP90Ms = 0, deviceFps = 0;
  std::map<std::string, double> stageMedianMs;
  io::Json params;  // stage_params_json.hpp
  io::Json toJson() const;
};

// Throws InvalidArgument for bad counts, a benchmark that cannot take frames,
// or an input with no frame left to time after the warm-up; what
// io::openSource throws for a bad INPUT.
PipelineBenchResult benchPipeline(Backend& backend, const PipelineBenchConfig& config);

}  // namespace strand::eval
