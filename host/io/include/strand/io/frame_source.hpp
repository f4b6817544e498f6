// The input layer of every command and tracker that takes frames: one INPUT
// string (input.hpp) becomes a stream of Frames, read in a FrameRange, with
// timestamps, decoded ahead of the consumer on its own thread.
//
// Timestamps: a video's come from its container (CAP_PROP_POS_MSEC) when it
// has them; otherwise, and for image sequences, frame index * 1000 / fps.
// A given fps never overrides container timestamps: they are what the
// camera recorded, and the fps is only the fallback.
//
//   io::SourceOptions options;
//   options.range.step = 2;
//   auto source = io::openSource("clip.mp4", options);
//   while (auto frame = source->next()) process(frame->index, frame->timestampMs, frame->grey());
#pragma once

#include <memory>
#include <optional>
#include <string>

#include "strand/io/frame.hpp"
#include "strand/io/frame_range.hpp"
#include "strand/io/input.hpp"

namespace strand::io {

// The frame rate for timestamps when neither the container nor the caller
// gives one (image sequences, videos without timing).
inline constexpr double kDefaultFps = 30.0;
// Frames decoded ahead of the consumer: enough for a pipeline with two or
// three frames in flight, small enough for 4K frames (4 x 24 MB).
inline constexpr int kDefaultQueueCapacity = 4;

struct SourceOptions {
  FrameRange range;
  // Timestamp fallback in frames per second, > 0; 0: a video's nominal rate
  // (CAP_PROP_FPS) when it reports one, otherwise kDefaultFps.
  double fps = 0;
  // Capacity of the decode thread's queue (PrefetchSource), >= 1; 0: decode
  // on the consumer's thread (no thread).
  int queueCapacity = kDefaultQueueCapacity;
};

// Throws InvalidArgument naming the bad field (range, fps, queueCapacity).
void validateOptions(const SourceOptions& options);

// What a source reads. Fixed when the source opens, so any thread may read it.
struct SourceInfo {
  std::string name;  // the path, pattern, folder or "camera N", for messages
  InputKind kind = InputKind::Video;
  // Frames the range will deliver when known before reading (for progress
  // and ETA): exact for images and sequences, the container's estimate for
  // videos, unset for an unbounded camera or a video without a frame count.
  std::optional<int> frames;
  // The source's frame rate (frames per second of source indices): a
  // video's or camera's nominal rate (CAP_PROP_FPS) when it reports one,
  // else SourceOptions::fps when given, else kDefaultFps. What a picture
  // stream of the results (an overlay video) plays at to keep the source's
  // speed.
  double fps = kDefaultFps;
};

class FrameSource {
 public:
  virtual ~FrameSource() = default;
  FrameSource(const FrameSource&) = delete;
  FrameSource& operator=(const FrameSource&) = delete;

  // The next frame of the range, or nullopt after its last frame. Throws
  // strand::Error naming the source and frame: Io when a frame cannot be
  // read or the source ends before a bounded range does, InvalidImage when
  // a frame's size or type differs from the first frame's or is not one
  // Frame::image allows. After an error the source is finished.
  virtual std::optional<Frame> next() = 0;

  const SourceInfo& info() const noexcept { return info_; }

 protected:
  explicit FrameSource(SourceInfo info) : info_(std::move(info)) {}

 private:
  SourceInfo info_;
};

// Opens an INPUT string (input.hpp) for options.range. Errors found on
// opening are thrown here: a missing file, an empty glob or folder, a video
// or camera that cannot be opened, a range past the end of a sequence.
// With options.queueCapacity > 0 the frames are decoded on a PrefetchSource
// thread.
std::unique_ptr<FrameSource> openSource(const std::string& input, const SourceOptions& options = {});
// The same for an input already resolved.
std::unique_ptr<FrameSource> openSource(const Input& input, const SourceOptions& options = {});

}  // namespace strand::io
