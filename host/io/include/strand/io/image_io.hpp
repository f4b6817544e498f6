// File I/O for the command line, on OpenCV: anything cv::imread reads in,
// 32-bit float TIFFs out.
#pragma once

#include <opencv2/core.hpp>
#include <string>

#include "strand/image.hpp"
#include "strand/io/convert.hpp"

namespace strand::io {

// Reads with IMREAD_UNCHANGED (keeps 16-bit and float data) and converts to
// grey [0,1]. Throws Io when the file is missing or unreadable.
Image readGrey(const std::string& path, const GreyOptions& options = {});
// Writes a 1- or 2-channel float image as a 32-bit float TIFF (see
// float_tiff.hpp; 1-channel files also open with cv::imread). Throws Io.
void writeFloatTiff(const std::string& path, const Image& image);
// Writes any 8-bit picture (PNG, ...). Throws Io on failure.
void writePicture(const std::string& path, const cv::Mat& picture);

// False-colour direction picture (as Fig. 3.2 of Jackson 2016): hue is the
// orientation (0..180 degrees), brightness the magnitude (scaled to the
// 99.5th percentile).
cv::Mat directionPicture(const Image& direction);

}  // namespace strand::io
