// Consecutive frame pairs of a source through the optical-flow stage, as
// `strand flow` and `strand motion-segment` stream a sequence: one Pipeline
// sized on the first frame, two pairs in flight (the flow of pair t+1
// computes while the caller consumes pair t), results in order.
#pragma once

#include <functional>
#include <string>

#include "strand/backend.hpp"
#include "strand/io/convert.hpp"
#include "strand/io/frame_source.hpp"
#include "strand/optical_flow.hpp"
#include "strand/pipeline.hpp"

namespace strand::cli {

// One pair: source indices of its two frames, the first one's timestamp,
// and (when asked for) the first frame's grey image, e.g. for an overlay.
struct FlowPair {
  int frame = 0, next = 0;
  double timestampMs = 0;
  Image grey;
};

struct FlowPairStream {
  int pairs = 0;
  int width = 0, height = 0;
};

struct FlowPairOptions {
  io::GreyOptions grey;
  bool keepGrey = false;
  // Called once with the frames' size before the pipeline is built: the
  // place to validate what depends on it (throws to stop).
  std::function<void(int width, int height)> onSize;
  // The command, for the message when the source gives fewer than two
  // frames; rangeGiven says whether a frame range narrowed it.
  std::string command = "flow";
  bool rangeGiven = false;
};

// Streams every consecutive pair of source through makeOpticalFlowStage(params)
// on backend; done gets each pair with its result (the "flow" read-back).
// Throws InvalidArgument naming the input when there is no pair.
FlowPairStream streamFlowPairs(io::FrameSource& source, Backend& backend, const FlowParams& params,
                               const FlowPairOptions& options,
                               const std::function<void(FlowPair&, FrameResult&)>& done);

}  // namespace strand::cli
