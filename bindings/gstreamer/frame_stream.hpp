// The streaming core both elements share, on top of GstBaseTransform's
// submit_input_buffer / generate_output split: frames in flight (submit
// buffer t, push the result of t - (depth - 1)), each output stamped with
// its own input's timestamps, drain at EOS and before a caps change, drop at
// a flush, the LATENCY answer, and engine errors turned into
// GST_ELEMENT_ERROR. The elements only say how to build their pipeline,
// submit a frame and render a result.
#pragma once

#include <gst/base/gstbasetransform.h>
#include <gst/video/video.h>

#include <chrono>
#include <cstdint>
#include <deque>
#include <exception>
#include <functional>
#include <memory>
#include <mutex>
#include <vector>

#include "strand/backend.hpp"
#include "strand/pipeline.hpp"

namespace strand::gst {

struct BufferUnref {
  void operator()(GstBuffer* b) const noexcept { gst_buffer_unref(b); }
};
using BufferRef = std::unique_ptr<GstBuffer, BufferUnref>;
struct CapsUnref {
  void operator()(GstCaps* c) const noexcept { gst_caps_unref(c); }
};

// One frame submitted and not yet pushed.
struct PendingFrame {
  std::uint64_t id = 0;
  GstClockTime pts = GST_CLOCK_TIME_NONE;
  GstClockTime dts = GST_CLOCK_TIME_NONE;
  GstClockTime duration = GST_CLOCK_TIME_NONE;
  guint64 offset = GST_BUFFER_OFFSET_NONE;
  guint64 offsetEnd = GST_BUFFER_OFFSET_NONE;
  bool discont = false;
  BufferRef input;  // only where the render draws over the input
  std::chrono::steady_clock::time_point arrived;
};

// Posts GST_ELEMENT_ERROR with the engine's one-line message.
void postEngineError(GstElement* element, const std::exception& e);

// Runs f; an exception becomes GST_ELEMENT_ERROR and false. Nothing escapes
// into GStreamer's C code.
template <typename F>
bool guarded(GstElement* element, F&& f) noexcept {
  try {
    f();
    return true;
  } catch (const std::exception& e) {
    postEngineError(element, e);
  } catch (...) {
    postEngineError(element, std::runtime_error("unknown exception"));
  }
  return false;
}

class FrameStream {
 public:
  // Makes the output buffer of a finished frame (its timestamps are set
  // afterwards). May throw.
  using Render = std::function<GstBuffer*(PendingFrame&, FrameResult&)>;

  explicit FrameStream(GstBaseTransform* element) : element_(element) {}
  // Waits for the frames still on the device before their buffers go.
  ~FrameStream() { close(); }
  FrameStream(const FrameStream&) = delete;
  FrameStream& operator=(const FrameStream&) = delete;

  // The device, opened again only when the backend or index changed.
  Backend& backend(BackendKind kind, int device);
  // A new pipeline (a new size, format or parameters); pending frames are
  // dropped, so drain() first to keep them. frameDuration: one input frame
  // (GST_CLOCK_TIME_NONE for a variable frame rate). Posts a LATENCY
  // message when the added latency changes.
  void start(std::unique_ptr<Pipeline> pipeline, int depth, GstClockTime frameDuration, Render render);
  Pipeline* pipeline() { return pipeline_.get(); }

  // Remembers a frame just submitted to pipeline(); keepInput holds a ref
  // on `input` until its output is made.
  void add(std::uint64_t id, GstBuffer* input, bool keepInput, std::chrono::steady_clock::time_point arrived);
  // generate_output: the oldest frame's output once depth frames are
  // pending, else nullptr (GST_FLOW_OK).
  GstFlowReturn next(GstBuffer** out);
  // Pushes every pending output downstream (EOS, a caps change).
  GstFlowReturn drain();
  // Waits for and forgets every pending frame (FLUSH_STOP).
  void discard() noexcept;
  // discard(), then drops the pipeline and the device (stop()).
  void close() noexcept;

  // GstBaseTransform asks again for caps that failed (at the next buffer);
  // the element says why once, not on every try.
  void rememberFailedCaps(GstCaps* caps);
  bool failedBefore(GstCaps* caps) const;

  // Adds the frames held back to an answered LATENCY query.
  void addLatency(GstQuery* query) const;
  // The element's own latency per frame (input to output, wall clock).
  double lastLatencyMs() const;
  double medianLatencyMs() const;

 private:
  GstFlowReturn produce(GstBuffer** out);

  GstBaseTransform* element_;
  std::unique_ptr<Backend> backend_;
  BackendKind backendKind_ = BackendKind::Cpu;
  int deviceIndex_ = -1;
  std::unique_ptr<Pipeline> pipeline_;
  Render render_;
  std::deque<PendingFrame> pending_;
  std::unique_ptr<GstCaps, CapsUnref> failedCaps_;

  mutable std::mutex mutex_;  // the fields below are read from other threads
  std::size_t depth_ = 2;
  GstClockTime addedLatency_ = 0;
  std::vector<double> recentMs_;  // ring of the last kRecent latencies
  std::size_t recentNext_ = 0;
  double lastMs_ = 0.0;
};

// Frame duration from a framerate (GST_CLOCK_TIME_NONE when variable).
GstClockTime frameDurationOf(const GstVideoInfo& info);

}  // namespace strand::gst
