// Where the two views of a stereo pair lie when one stream carries both:
// side by side, top and bottom, or a catadioptric frame (the camera's direct
// view and its view in a planar mirror) given as two rectangles. io does not
// depend on geometry, so the rectangles are plain cv::Rects;
// strand/geometry/catadioptric_input.hpp maps geometry::ViewRegions onto
// them.
#pragma once

#include <opencv2/core.hpp>
#include <string>
#include <string_view>
#include <utility>

namespace strand::io {

enum class StereoLayout {
  SideBySide,  // "sbs": left view in the left half, right view in the right half
  TopBottom,   // "tb": left view in the top half, right view in the bottom half
};
// "sbs" or "tb"; anything else is InvalidArgument naming the accepted values.
StereoLayout parseStereoLayout(std::string_view text);
const char* toString(StereoLayout layout);  // "sbs", "tb"

struct CatadioptricRects {
  cv::Rect direct;  // the direct view: the pair's left view
  cv::Rect mirror;  // the mirrored view: the pair's right view
  // Flip the mirror view left-right (a copy) so that it reads like a direct
  // view; a point x in it lies at frame column mirror.x + mirror.width - 1 - x.
  bool flipMirror = false;
};

// Throws InvalidArgument naming the rectangle when one is empty, not inside
// the frame, or when the two overlap.
void validateRects(const CatadioptricRects& rects, cv::Size frame);

// The two views of one frame, (left, right). They are ROIs that share the
// frame's pixels (the flipped mirror view is a copy): clone one before
// writing into it. Throws InvalidImage for an empty frame or, for sbs and
// tb, an odd width or height (the halves would differ by a line; crop the
// frame first if that is intended), and InvalidArgument for bad rects.
std::pair<cv::Mat, cv::Mat> splitFrame(const cv::Mat& frame, StereoLayout layout);
std::pair<cv::Mat, cv::Mat> splitFrame(const cv::Mat& frame, const CatadioptricRects& rects);

}  // namespace strand::io
