// Timing of one stage on one backend, shared by `strand bench` and the
// bench/ programs. Device time comes from the stage timers (Vulkan
// timestamps, OpenCL profiling events, steady clock on cpu); wall time is
// submit-to-results per frame, upload and readback included.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "strand/backend.hpp"
#include "strand/io/json.hpp"
#include "strand/stage_registry.hpp"

namespace strand::eval {

struct StageBenchConfig {
  std::string stage = "frangi";  // a benchmark of the stage registry (strand::benchNames())
  int width = 640;
  int height = 480;
  int frames = 30;  // timed frames
  int warmup = 3;   // untimed frames first
  bool wall = false;
  // Frames submitted before the oldest is waited for. 1 (the default) times
  // each stage alone; with 2 the next frame is recorded while one runs, and
  // on the cpu drivers a stage timer then also counts the other frame's work.
  int framesInFlight = 1;
  StageParamSet params;  // per stage name; a missing stage runs with its defaults
};

struct StageBenchResult {
  std::string stage, backend, device, timing;
  int width = 0, height = 0, frames = 0;
  double medianMs = 0, p90Ms = 0, mpixPerS = 0;
  // Set by runBenchCase (0: not a strand pipeline run, left out of the JSON).
  int warmup = 0, framesInFlight = 0;
  // {"frangi": {"sigmas": [2], ...}, ...}: the Params of every stage that ran
  // (stage_params_json.hpp). Null when not known (left out of the JSON).
  io::Json params;
  // The user's frames (`strand bench STAGE --input`): the INPUT string, its
  // kind and the distinct frames timed. Empty input: the synthetic inputs.
  std::string input, inputKind;
  int inputFrames = 0;
  io::Json toJson() const;
};

// Runs the registry's benchmark config.stage on the synthetic inputs of
// eval/bench_inputs.hpp. Throws InvalidArgument for an unknown stage or bad
// counts, naming the known stages.
StageBenchResult benchStage(Backend& backend, const StageBenchConfig& config);
// The timing loop behind benchStage, for a case built by hand; config.stage
// only names the result row.
// With frameInputs, frame i (warm-up included) submits frameInputs[i % size]
// instead of benchCase.inputs (the user's frames, frame_bench_inputs.hpp).
StageBenchResult runBenchCase(Backend& backend, BenchCase benchCase, const StageBenchConfig& config,
                              std::vector<std::map<std::string, Image>> frameInputs = {});

// The result row for per-frame samples (ms) of one stage on one backend;
// width x height are the pixels (or samples) each frame processes.
StageBenchResult summarizeBench(const Backend& backend, const std::string& stage, bool wall, int width,
                                int height, std::vector<double> samples);

// Median and 90th percentile of a sample.
std::pair<double, double> medianP90(std::vector<double> v);

}  // namespace strand::eval
