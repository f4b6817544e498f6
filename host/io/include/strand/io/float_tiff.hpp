// 32-bit float TIFF files with 1 or 2 samples per pixel, through libtiff.
// OpenCV's TIFF codec writes only 1, 3 or 4 channels and, when reading,
// downgrades any other sample count to 8 bits, so 2-channel direction fields
// need libtiff directly. 1-channel files are also readable by cv::imread.
#pragma once

#include <string>

#include "strand/image.hpp"

namespace strand::io {

// Uncompressed, contiguous samples, SAMPLEFORMAT_IEEEFP, MINISBLACK; the
// second sample of a 2-channel file is an unspecified extra sample.
void writeFloatTiffFile(const std::string& path, const Image& image);
// Reads what writeFloatTiffFile writes (and any 1/2-sample float32 TIFF);
// throws Io naming the problem for anything else or a corrupt file.
Image readFloatTiffFile(const std::string& path);

}  // namespace strand::io
