#include "strand/tracking/needle/detection_region.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "strand/error.hpp"

namespace strand::tracking::needle {
namespace {

std::string typeName(const cv::Mat& m) {
  return cv::typeToString(m.type());
}

}  // namespace

cv::Rect detectionRegion(const NeedleLine& kinematic, cv::Size image, double margin) {
  require(kinematic.entry.allFinite() && std::isfinite(kinematic.angle) && std::isfinite(kinematic.length),
          ErrorCode::InvalidArgument, "needle detection region", "the kinematic line is not finite");
  require(std::isfinite(margin) && margin >= 0, ErrorCode::InvalidArgument, "needle detection region",
          "the margin must be finite and >= 0");
  const Box b = boundingBox(kinematic, margin);
  const int x0 = static_cast<int>(std::floor(b.x0)), y0 = static_cast<int>(std::floor(b.y0));
  const int x1 = static_cast<int>(std::ceil(b.x1)), y1 = static_cast<int>(std::ceil(b.y1));
  const cv::Rect wanted(x0, y0, x1 - x0 + 1, y1 - y0 + 1);
  const cv::Rect clipped = wanted & cv::Rect(0, 0, image.width, image.height);
  if (clipped.width < 2 || clipped.height < 2) {
    std::ostringstream s;
    s << "the region [" << x0 << ", " << y0 << "]-[" << x1 << ", " << y1
      << "] around the kinematic needle lies outside the " << image.width << "x" << image.height << " image";
    throw Error(ErrorCode::InvalidArgument, "needle detection region", s.str());
  }
  return clipped;
}

void requireDetectorFrames(const cv::Mat& frame, const cv::Mat& previous, const std::string& detector) {
  require(!frame.empty(), ErrorCode::InvalidImage, detector, "the frame is empty");
  require(frame.type() == CV_8UC1, ErrorCode::InvalidImage, detector,
          "the frame must be 8-bit grey (CV_8UC1), got " + typeName(frame));
  if (previous.empty()) return;
  require(previous.type() == CV_8UC1, ErrorCode::InvalidImage, detector,
          "the previous frame must be 8-bit grey (CV_8UC1), got " + typeName(previous));
  require(previous.size() == frame.size(), ErrorCode::InvalidImage, detector,
          "the previous frame is " + std::to_string(previous.cols) + "x" + std::to_string(previous.rows) +
              ", the frame " + std::to_string(frame.cols) + "x" + std::to_string(frame.rows));
}

cv::Mat filteredRegion(const cv::Mat& frame, const cv::Rect& region, int medianKernel) {
  require(medianKernel >= 1 && medianKernel % 2 == 1, ErrorCode::InvalidArgument, "needle detection region",
          "the median kernel must be odd and >= 1");
  cv::Mat out;
  if (medianKernel == 1)
    frame(region).copyTo(out);
  else
    cv::medianBlur(frame(region), out, medianKernel);
  return out;
}

cv::Mat whiteTopHat(const cv::Mat& region, int size) {
  require(size >= 1, ErrorCode::InvalidArgument, "needle detection region", "the top-hat size must be >= 1");
  cv::Mat out;
  cv::morphologyEx(region, out, cv::MORPH_TOPHAT, cv::getStructuringElement(cv::MORPH_ELLIPSE, {size, size}));
  return out;
}

double otsuBelowEntryRow(const cv::Mat& region, double entryRow) {
  const int first = std::clamp(static_cast<int>(std::floor(entryRow)) + 1, 0, region.rows);
  const cv::Mat below = region.rows - first >= 2 ? region.rowRange(first, region.rows) : region;
  cv::Mat scratch;
  return cv::threshold(below, scratch, 0, 255, cv::THRESH_BINARY | cv::THRESH_OTSU);
}

}  // namespace strand::tracking::needle
