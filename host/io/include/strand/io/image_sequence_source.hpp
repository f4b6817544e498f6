// A FrameSource over image files: one image, a folder or a glob. The file
// list is known on opening, so a range past its end is an error before the
// first frame is decoded.
#pragma once

#include <string>
#include <vector>

#include "strand/io/frame_source.hpp"

namespace strand::io {

class ImageSequenceSource : public FrameSource {
 public:
  // files in frame order (frame i is files[i]); name is the pattern, folder
  // or file, for messages. Images are read as stored (cv::IMREAD_UNCHANGED:
  // 16-bit and float stay so, alpha stays). Timestamps are
  // index * 1000 / fps, with options.fps or kDefaultFps. Throws
  // InvalidArgument for bad options and Io when the range starts or ends
  // past the last file. Decodes on the caller's thread (openSource adds the
  // decode thread).
  ImageSequenceSource(std::vector<std::string> files, std::string name, InputKind kind,
                      const SourceOptions& options);

  std::optional<Frame> next() override;

 private:
  std::vector<std::string> files_;
  FrameRange range_;
  double fps_;
  int delivered_ = 0;
  bool finished_ = false;
  StreamShape shape_;
};

}  // namespace strand::io
