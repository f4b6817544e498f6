// One decoded frame as a source delivers it: the picture exactly as decoded
// (so overlays and 16-bit data keep their colours and precision) plus what a
// tracker needs to place it in time.
#pragma once

#include <opencv2/core.hpp>
#include <string>

#include "strand/image.hpp"
#include "strand/io/convert.hpp"

namespace strand::io {

struct Frame {
  int index = -1;          // source frame number (0-based position in the video or sequence)
  double timestampMs = 0;  // presentation time, see FrameSource for where it comes from
  // As decoded: CV_8U, CV_16U or CV_32F with 1, 3 or 4 channels (BGR(A) order).
  // Owns its pixels: a later frame never overwrites them, so several frames
  // can be in flight at once.
  cv::Mat image;
  std::string path;  // the image file it came from; empty for videos and cameras

  // The engine's grey float image (io::toGrey). Errors name this frame.
  Image grey(const GreyOptions& options = {}) const;
  // "frame 3 (dir/3.png)" or "frame 3", for messages.
  std::string describe() const;
};

// "64x48 8UC3": size and type, for messages about mismatched frames.
std::string describeMat(const cv::Mat& m);

// Throws InvalidImage (context: what) unless m is non-empty, CV_8U, CV_16U or
// CV_32F, with 1, 3 or 4 channels: the frames every source delivers.
void validateFrameMat(const cv::Mat& m, const std::string& what);

// Frames of one stream keep the first frame's size and type: a pipeline
// sized on frame 0 would otherwise fail later, far from the cause. check()
// remembers the first frame and throws InvalidImage naming the source, the
// frame and both shapes when a later one differs.
class StreamShape {
 public:
  void check(const Frame& frame, const std::string& sourceName);

 private:
  cv::Size size_;
  int type_ = -1;
  int firstIndex_ = -1;
};

}  // namespace strand::io
