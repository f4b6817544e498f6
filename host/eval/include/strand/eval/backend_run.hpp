// One stage chain run over a frame sequence on one backend, with the
// per-frame timings kept as series: what `strand demo` plots and tabulates
// per backend. Frames go through a Pipeline with two frames in flight, as
// in `strand frangi` on a video; the first `warmup` frames are left out of
// the series and the medians.
#pragma once

#include <functional>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "strand/backend.hpp"
#include "strand/image.hpp"
#include "strand/io/json.hpp"
#include "strand/stages.hpp"

namespace strand::eval {

struct BackendRun {
  std::string backend, device;
  int width = 0, height = 0;
  int frames = 0;  // timed frames (warm-up excluded)
  // Per timed frame: the device time of each stage (by stage name), and the
  // submit-to-results wall time (upload, stages and read-back).
  std::vector<std::string> stageNames;
  std::vector<std::vector<double>> stageMs;  // [stage][frame]
  std::vector<double> latencyMs;
  double wallSeconds = 0;  // first timed submit to last result
  // The last frame's read-back outputs, and its input (the pair's second
  // image for the flow).
  std::map<std::string, Image> outputs;
  Image lastFrame;

  double medianStageMs(std::size_t stage) const;
  double medianLatencyMs() const;
  double p90LatencyMs() const;
  double framesPerSecond() const;
  // Medians, p90, fps and the series; no pictures.
  io::Json toJson() const;
};

// Called with each frame's index (warm-up frames included) and its
// read-back outputs, in frame order.
using FrameOutputs = std::function<void(std::size_t index, const std::map<std::string, Image>& outputs)>;

// Frangi (+ the directional blur when given) on each frame. Reads back
// vesselness, direction and, with the blur, blurred_direction.
BackendRun runSegmentation(Backend& backend, const std::vector<Image>& frames, const FrangiParams& frangi,
                           const std::optional<BlurParams>& blur, int warmup,
                           const FrameOutputs& onFrame = {});

// Optical flow on each (previous, next) pair. Reads back the flow.
using FramePair = std::pair<Image, Image>;
BackendRun runFlow(Backend& backend, const std::vector<FramePair>& pairs, const FlowParams& flow, int warmup,
                   const FrameOutputs& onFrame = {});

}  // namespace strand::eval
