#include "strand/io/frame.hpp"

#include "strand/error.hpp"

namespace strand::io {

std::string Frame::describe() const {
  std::string s = "frame " + std::to_string(index);
  if (!path.empty()) s += " (" + path + ")";
  return s;
}

Image Frame::grey(const GreyOptions& options) const {
  try {
    return toGrey(image, options);
  } catch (const Error& e) {
    throw Error(e.code(), describe(), e.what());
  }
}

std::string describeMat(const cv::Mat& m) {
  return std::to_string(m.cols) + "x" + std::to_string(m.rows) + " " + cv::typeToString(m.type()).substr(3);
}

void validateFrameMat(const cv::Mat& m, const std::string& what) {
  require(!m.empty(), ErrorCode::InvalidImage, what, "the frame is empty");
  const int depth = m.depth(), ch = m.channels();
  require((depth == CV_8U || depth == CV_16U || depth == CV_32F) && (ch == 1 || ch == 3 || ch == 4),
          ErrorCode::InvalidImage, what,
          "unsupported frame type " + describeMat(m) +
              " (expected 8-bit, 16-bit or float with 1, 3 or 4 channels)");
}

void StreamShape::check(const Frame& frame, const std::string& sourceName) {
  if (firstIndex_ < 0) {
    size_ = frame.image.size();
    type_ = frame.image.type();
    firstIndex_ = frame.index;
    return;
  }
  if (frame.image.size() == size_ && frame.image.type() == type_) return;
  const std::string before = std::to_string(size_.width) + "x" + std::to_string(size_.height) + " " +
                             cv::typeToString(type_).substr(3);
  throw Error(ErrorCode::InvalidImage, sourceName,
              frame.describe() + " is " + describeMat(frame.image) + " but frame " +
                  std::to_string(firstIndex_) + " was " + before +
                  " (the frame size and type may not change mid-stream)");
}

}  // namespace strand::io
