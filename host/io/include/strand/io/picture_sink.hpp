// A stream of 8-bit BGR pictures (overlays) to a video file or to a folder
// of PNGs. The path decides which: .avi (MJPG), .mp4 (mp4v) and .mkv (MJPG)
// are videos, anything else is a folder (created when missing) that gets
// frame_NNNNNN_<what>.png per frame.
#pragma once

#include <memory>
#include <opencv2/core.hpp>
#include <string>

namespace strand::io {

// True when path ends in .avi, .mp4 or .mkv (case-insensitive).
bool isVideoPath(const std::string& path);

class PictureSink {
 public:
  virtual ~PictureSink() = default;
  PictureSink(const PictureSink&) = delete;
  PictureSink& operator=(const PictureSink&) = delete;

  // Appends the picture of source frame index. A video takes the first
  // picture's size; later pictures must have it. Throws Io on failure.
  virtual void write(const cv::Mat& bgr, int index) = 0;
  // Finishes the file (a video's index) and, for a video, renames it over
  // the target (atomic_file.hpp). Destroyed without close() (an error), a
  // video sink removes its partial file and leaves the old one.
  virtual void close() {}

 protected:
  PictureSink() = default;
};

// Opens path as above. Checks what can be checked before any work: a video's
// folder exists, a folder can be created. Throws Io naming option and path.
// fps: a video's frame rate; what: the name part of the PNG files.
std::unique_ptr<PictureSink> openPictureSink(const std::string& path, double fps, const std::string& what,
                                             const std::string& option);

}  // namespace strand::io
