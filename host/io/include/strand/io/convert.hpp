// Conversion of camera frames (OpenCV matrices) into the engine's float grey
// images, and back.
#pragma once

#include <opencv2/core.hpp>

#include "strand/image.hpp"

namespace strand::io {

struct GreyOptions {
  // -1: weighted luma Y = 0.299 R + 0.587 G + 0.114 B (ITU-R BT.601, as
  // cv::cvtColor); 0, 1, 2: take that channel of B, G, R (OpenCV order).
  int channel = -1;
};

// Accepts CV_8U (/255), CV_16U (/65535) and CV_32F (as is) with 1, 3 or 4
// channels. Throws InvalidImage for empty input, other depths and
// non-finite float pixels.
Image toGrey(const cv::Mat& frame, const GreyOptions& options = {});

// Float image with the same channel count (CV_32FC1 or CV_32FC2); copies.
cv::Mat toMat(const Image& image);
Image fromMat(const cv::Mat& floatMat);

}  // namespace strand::io
