#include <algorithm>
#include <filesystem>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "strand/error.hpp"
#include "strand/io/image_io.hpp"
#include "strand/motion/label_mask.hpp"

namespace strand::motion {

LabelMask::LabelMask(int width, int height, std::uint8_t fill) : width_(width), height_(height) {
  require(width > 0 && height > 0, ErrorCode::InvalidArgument, "LabelMask",
          "width and height must be positive");
  labels_.assign(static_cast<std::size_t>(width) * static_cast<std::size_t>(height), fill ? 1 : 0);
}

std::size_t LabelMask::count() const noexcept {
  return static_cast<std::size_t>(std::count(labels_.begin(), labels_.end(), std::uint8_t{1}));
}

double intersectionOverUnion(const LabelMask& a, const LabelMask& b) {
  require(a.width() == b.width() && a.height() == b.height(), ErrorCode::InvalidImage,
          "intersectionOverUnion", "masks differ in size");
  std::size_t inter = 0, uni = 0;
  for (int y = 0; y < a.height(); ++y) {
    for (int x = 0; x < a.width(); ++x) {
      inter += a.at(x, y) && b.at(x, y);
      uni += a.at(x, y) || b.at(x, y);
    }
  }
  return uni == 0 ? 1.0 : static_cast<double>(inter) / static_cast<double>(uni);
}

void writeMaskPicture(const std::string& path, const LabelMask& mask) {
  require(!mask.empty(), ErrorCode::InvalidImage, path, "empty mask");
  cv::Mat m(mask.height(), mask.width(), CV_8UC1);
  for (int y = 0; y < mask.height(); ++y)
    for (int x = 0; x < mask.width(); ++x) m.at<unsigned char>(y, x) = mask.at(x, y) ? 255 : 0;
  io::writePicture(path, m);
}

LabelMask readMaskPicture(const std::string& path) {
  const Image grey = io::readGrey(path);
  LabelMask mask(grey.width(), grey.height());
  for (int y = 0; y < grey.height(); ++y)
    for (int x = 0; x < grey.width(); ++x) mask.set(x, y, grey.at(x, y) >= 0.5f);
  return mask;
}

}  // namespace strand::motion
