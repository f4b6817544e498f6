// Stereo input: pairs of frames, from two streams (a left and a right
// INPUT, paired by frame index) or from one stream that carries both views
// (stereo_layout.hpp: sbs, tb, or catadioptric rectangles). Each stream has
// its own decode thread when its options ask for one (SourceOptions), so
// two videos decode in parallel; a split happens on the consumer's thread
// and costs only ROI headers (a copy for a flipped mirror).
//
//   auto stereo = io::openStereo("left.mp4", "right.mp4");
//   while (auto pair = stereo->next()) track(pair->left, pair->right);
#pragma once

#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "strand/io/frame_source.hpp"
#include "strand/io/stereo_layout.hpp"

namespace strand::io {

struct StereoFrame {
  int index = -1;          // source frame number (the same in both streams)
  double timestampMs = 0;  // the left stream's (or the single stream's) timestamp
  cv::Mat left;            // left view, or the direct view of a catadioptric frame
  cv::Mat right;           // right view, or the mirror view
  // Both views have the same size and type, except catadioptric views,
  // whose rectangles may differ in size.

  Image leftGrey(const GreyOptions& options = {}) const;   // io::toGrey; errors name the frame
  Image rightGrey(const GreyOptions& options = {}) const;  // io::toGrey; errors name the frame
};

class StereoSource {
 public:
  virtual ~StereoSource() = default;
  StereoSource(const StereoSource&) = delete;
  StereoSource& operator=(const StereoSource&) = delete;

  // The next pair, or nullopt after the last. Throws what the streams throw
  // and, for two streams, Io when one ends before the other and
  // InvalidImage when the two frames of a pair differ in size or type (both
  // name the frame); for a split stream, InvalidImage or InvalidArgument
  // when the frame cannot be split (odd size, rectangles outside it).
  virtual std::optional<StereoFrame> next() = 0;

  // "left.mp4 + right.mp4", "clip.mp4 (sbs)", for messages.
  const std::string& name() const noexcept { return name_; }

 protected:
  explicit StereoSource(std::string name) : name_(std::move(name)) {}

 private:
  std::string name_;
};

// Chooses the catadioptric rectangles from the first frame's size (for
// example geometry's default split at mid-width); called once.
using RectsForSize = std::function<CatadioptricRects(cv::Size frame)>;

// Two streams, paired by index. Give both the same range.
std::unique_ptr<StereoSource> pairStreams(std::unique_ptr<FrameSource> left,
                                          std::unique_ptr<FrameSource> right);
// One stream, split into halves.
std::unique_ptr<StereoSource> splitStream(std::unique_ptr<FrameSource> source, StereoLayout layout);
// One catadioptric stream, split into the direct (left) and mirror (right) view.
std::unique_ptr<StereoSource> splitStream(std::unique_ptr<FrameSource> source,
                                          const CatadioptricRects& rects);
std::unique_ptr<StereoSource> splitStream(std::unique_ptr<FrameSource> source, RectsForSize rects);

// The same from INPUT strings (input.hpp), opened with openSource(options);
// a two-stream pair opens both with the same options.
std::unique_ptr<StereoSource> openStereo(const std::string& left, const std::string& right,
                                         const SourceOptions& options = {});
std::unique_ptr<StereoSource> openStereo(const std::string& input, StereoLayout layout,
                                         const SourceOptions& options = {});
std::unique_ptr<StereoSource> openStereo(const std::string& input, const CatadioptricRects& rects,
                                         const SourceOptions& options = {});

}  // namespace strand::io
