#include "strand/io/stereo_layout.hpp"

#include <string>

#include "strand/error.hpp"

namespace strand::io {

StereoLayout parseStereoLayout(std::string_view text) {
  if (text == "sbs") return StereoLayout::SideBySide;
  if (text == "tb") return StereoLayout::TopBottom;
  throw Error(ErrorCode::InvalidArgument, "stereo layout",
              "unknown layout '" + std::string(text) + "' (expected sbs or tb)");
}

const char* toString(StereoLayout layout) {
  return layout == StereoLayout::SideBySide ? "sbs" : "tb";
}

namespace {

std::string rectText(const cv::Rect& r) {
  return std::to_string(r.x) + "," + std::to_string(r.y) + "," + std::to_string(r.width) + "," +
         std::to_string(r.height);
}

}  // namespace

void validateRects(const CatadioptricRects& rects, cv::Size frame) {
  const cv::Rect all(0, 0, frame.width, frame.height);
  for (const auto& [rect, name] :
       {std::pair{rects.direct, "direct rect"}, std::pair{rects.mirror, "mirror rect"}}) {
    require(rect.width > 0 && rect.height > 0, ErrorCode::InvalidArgument, name,
            "rectangle " + rectText(rect) + " is empty");
    require((rect & all) == rect, ErrorCode::InvalidArgument, name,
            "rectangle " + rectText(rect) + " is not inside the " + std::to_string(frame.width) + "x" +
                std::to_string(frame.height) + " frame");
  }
  require((rects.direct & rects.mirror).area() == 0, ErrorCode::InvalidArgument, "catadioptric rects",
          "the direct rect " + rectText(rects.direct) + " and the mirror rect " + rectText(rects.mirror) +
              " overlap");
}

std::pair<cv::Mat, cv::Mat> splitFrame(const cv::Mat& frame, StereoLayout layout) {
  require(!frame.empty(), ErrorCode::InvalidImage, "stereo split", "the frame is empty");
  if (layout == StereoLayout::SideBySide) {
    require(frame.cols % 2 == 0, ErrorCode::InvalidImage, "side-by-side frame",
            "the width " + std::to_string(frame.cols) + " is odd, so the halves would differ by a column");
    const int half = frame.cols / 2;
    return {frame(cv::Rect(0, 0, half, frame.rows)), frame(cv::Rect(half, 0, half, frame.rows))};
  }
  require(frame.rows % 2 == 0, ErrorCode::InvalidImage, "top-bottom frame",
          "the height " + std::to_string(frame.rows) + " is odd, so the halves would differ by a row");
  const int half = frame.rows / 2;
  return {frame(cv::Rect(0, 0, frame.cols, half)), frame(cv::Rect(0, half, frame.cols, half))};
}

std::pair<cv::Mat, cv::Mat> splitFrame(const cv::Mat& frame, const CatadioptricRects& rects) {
  require(!frame.empty(), ErrorCode::InvalidImage, "catadioptric split", "the frame is empty");
  validateRects(rects, frame.size());
  cv::Mat mirror = frame(rects.mirror);
  if (rects.flipMirror) {
    cv::Mat flipped;
    cv::flip(mirror, flipped, 1);
    mirror = flipped;
  }
  return {frame(rects.direct), mirror};
}

}  // namespace strand::io
