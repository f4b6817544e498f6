// Timing of one stage on one backend, shared by `strand bench` and the
// bench/ programs. Device time comes from the stage timers (Vulkan
// timestamps, OpenCL profiling events, steady clock on cpu); wall time is
// submit-to-results per frame, upload and readback included.
#pragma once

#include <string>
#include <vector>

#include "strand/backend.hpp"
#include "strand/directional_blur.hpp"
#include "strand/frangi.hpp"
#include "strand/io/json.hpp"

namespace strand::eval {

struct StageBenchConfig {
  std::string stage = "frangi";  // frangi | blur | segment (frangi + blur)
  int width = 640;
  int height = 480;
  int frames = 30;  // timed frames
  int warmup = 3;   // untimed frames first
  bool wall = false;
  FrangiParams frangi;
  BlurParams blur;
};

struct StageBenchResult {
  std::string stage, backend, device, timing;
  int width = 0, height = 0, frames = 0;
  double medianMs = 0, p90Ms = 0, mpixPerS = 0;
  io::Json toJson() const;
};

StageBenchResult benchStage(Backend& backend, const StageBenchConfig& config);

// The result row for per-frame samples (ms) of one stage on one backend;
// width x height are the pixels (or samples) each frame processes.
StageBenchResult summarizeBench(const Backend& backend, const std::string& stage, bool wall, int width,
                                int height, std::vector<double> samples);

// Median and 90th percentile of a sample.
std::pair<double, double> medianP90(std::vector<double> v);

}  // namespace strand::eval
