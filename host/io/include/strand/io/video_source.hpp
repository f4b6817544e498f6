// A FrameSource over cv::VideoCapture: a video file or stream, or a camera.
//
// Seeking: frames before range.start and between steps are skipped with
// grab() (decoded, not converted) rather than CAP_PROP_POS_FRAMES, which
// lands on the wrong frame for many codecs: exact, at a cost proportional
// to start.
//
// Timestamps: CAP_PROP_POS_MSEC of each frame when the backend reports one
// (> 0; frame 0 at 0 ms agrees with the fallback), else index * 1000 / fps.
// OpenCV cannot tell a damaged frame from the end of a file, so a video
// that stops early looks like a short one: an error when the range is
// bounded or has not started, the end otherwise. A camera that stops
// delivering is always an error.
#pragma once

#include <memory>
#include <string>

#include "strand/io/frame_source.hpp"

namespace cv {
class VideoCapture;  // opencv2/videoio.hpp stays out of the includers of this header
}

namespace strand::io {

class VideoSource : public FrameSource {
 public:
  // Opens path (or a "scheme://" stream URL) with the FFmpeg backend when
  // this OpenCV has it, otherwise with any backend. Throws Io "no such
  // file" or "cannot open video" naming the path, InvalidArgument for bad
  // options. Timestamp fallback: options.fps, else the nominal rate, else
  // kDefaultFps.
  static std::unique_ptr<VideoSource> openFile(const std::string& path, const SourceOptions& options);
  // Opens camera `index`. Throws Io "cannot open camera N".
  static std::unique_ptr<VideoSource> openCamera(int index, const SourceOptions& options);
  ~VideoSource() override;

  std::optional<Frame> next() override;

 private:
  struct Opened {};  // only openFile and openCamera construct: make_unique without a naked new

 public:
  VideoSource(Opened, std::unique_ptr<cv::VideoCapture> capture, SourceInfo info,
              const SourceOptions& options, double fps);

 private:
  // Called when the capture delivers no frame `at`: the end of the range,
  // or an error when the range needed that frame.
  std::optional<Frame> ended(int at);

  std::unique_ptr<cv::VideoCapture> capture_;
  FrameRange range_;
  double fps_;
  bool live_;
  int position_ = 0;  // the source frame the capture reads next
  int delivered_ = 0;
  bool finished_ = false;
  StreamShape shape_;
};

}  // namespace strand::io
