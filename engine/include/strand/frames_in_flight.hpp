// Streaming through a Pipeline with a fixed number of frames submitted:
// submit() hands the oldest frame's result to the callback (in submission
// order) before it submits a new one once `depth` frames are pending, so
// frame t+1 computes while the caller consumes frame t. Each frame carries a
// caller tag (frame index, timestamp, ...) to its callback.
#pragma once

#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <string>
#include <utility>

#include "strand/error.hpp"
#include "strand/pipeline.hpp"

namespace strand {

template <class Tag>
class FramesInFlight {
 public:
  using Done = std::function<void(Tag&, FrameResult&)>;
  FramesInFlight(int depth, Done done) : depth_(depth), done_(std::move(done)) {
    require(depth_ >= 1, ErrorCode::InvalidArgument, "frames in flight", "must be at least 1");
  }
  void submit(Pipeline& pipeline, const std::map<std::string, Image>& inputs, Tag tag) {
    if (static_cast<int>(pending_.size()) == depth_) finishOldest(pipeline);
    pending_.emplace_back(pipeline.submit(inputs), std::move(tag));
  }
  // The same for a pipeline with the one input port.
  void submit(Pipeline& pipeline, const Image& frame, Tag tag) {
    if (static_cast<int>(pending_.size()) == depth_) finishOldest(pipeline);
    pending_.emplace_back(pipeline.submit(frame), std::move(tag));
  }
  // Hands every pending frame to the callback.
  void drain(Pipeline& pipeline) {
    while (!pending_.empty()) finishOldest(pipeline);
  }

 private:
  void finishOldest(Pipeline& pipeline) {
    auto [id, tag] = std::move(pending_.front());
    pending_.pop_front();
    FrameResult r = pipeline.wait(id);
    done_(tag, r);
  }

  int depth_;
  Done done_;
  std::deque<std::pair<std::uint64_t, Tag>> pending_;
};

}  // namespace strand
