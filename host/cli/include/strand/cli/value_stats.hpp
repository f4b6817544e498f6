// Summaries of a result image for the command outputs: the range and
// percentiles of Frangi's V, the mean and largest optical-flow magnitude.
#pragma once

#include <vector>

#include "strand/backend.hpp"
#include "strand/image.hpp"
#include "strand/io/json.hpp"

namespace strand::cli {

struct ValueStats {
  float min = 0, max = 0, p50 = 0, p99 = 0;
};
// Of a 1-channel image (nearest-rank percentiles).
ValueStats valueStats(const Image& image);
// Of a sequence: the smallest min, the largest max, and the median over
// frames of each frame's p50 and p99 (the pixels of every frame are not kept).
ValueStats sequenceStats(const std::vector<ValueStats>& frames);
// {"min": .., "max": .., "p50": .., "p99": ..}
io::Json toJson(const ValueStats& stats);
// Per-stage device times as {"label": ms, ...}, for the per-frame JSON records.
io::Json timingsJson(const std::vector<Timing>& timings);

struct FlowMagnitude {
  double mean = 0, max = 0;  // pixels
};
// Of a 2-channel flow (u, v).
FlowMagnitude flowMagnitude(const Image& flow);

}  // namespace strand::cli
