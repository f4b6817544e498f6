// Decoding on its own thread, ahead of the consumer. Wraps any FrameSource:
// a std::jthread calls its next() and fills a BoundedQueue, so decoding
// overlaps with the engine's work and a pipeline can keep two or more frames
// in flight.
//
// - Order and errors: frames arrive in the wrapped source's order. An
//   exception thrown by the wrapped source is delivered by next() at the
//   place of the frame it failed on (the frames before it arrive first) and
//   thrown again by every later call.
// - Shutdown: destroying the PrefetchSource (for example when the consumer
//   stops early) requests stop and joins the thread. A decoder blocked on a
//   full queue wakes and exits; one inside the wrapped source's next() (a
//   camera waiting for its frame) finishes that frame first.
#pragma once

#include <exception>
#include <memory>
#include <thread>
#include <variant>

#include "strand/io/bounded_queue.hpp"
#include "strand/io/frame_source.hpp"

namespace strand::io {

class PrefetchSource : public FrameSource {
 public:
  // Starts the decode thread at once. Throws InvalidArgument for a null
  // source or a capacity < 1.
  explicit PrefetchSource(std::unique_ptr<FrameSource> source, int capacity = kDefaultQueueCapacity);
  ~PrefetchSource() override;

  std::optional<Frame> next() override;

 private:
  struct End {};
  using Item = std::variant<Frame, std::exception_ptr, End>;
  void decode(std::stop_token stop);

  std::unique_ptr<FrameSource> source_;  // used by the decode thread only
  BoundedQueue<Item> queue_;
  bool finished_ = false;  // consumer side
  std::exception_ptr error_;
  std::jthread thread_;  // last member: stopped and joined before the queue and source go
};

}  // namespace strand::io
