#include "strand/image.hpp"

#include <cmath>

#include "strand/error.hpp"

namespace strand {

Image::Image(int width, int height, int channels, float fill) {
  require(width > 0 && height > 0, ErrorCode::InvalidImage, "Image",
          "size must be positive, got " + std::to_string(width) + "x" + std::to_string(height));
  require(channels >= 1 && channels <= 4, ErrorCode::InvalidImage, "Image",
          "channels must be 1..4, got " + std::to_string(channels));
  width_ = width;
  height_ = height;
  channels_ = channels;
  data_.assign(static_cast<std::size_t>(width) * height * channels, fill);
}

void validateImage(const Image& image, int expectedChannels, const std::string& what) {
  require(!image.empty(), ErrorCode::InvalidImage, what, "image is empty");
  require(image.channels() == expectedChannels, ErrorCode::InvalidImage, what,
          "expected " + std::to_string(expectedChannels) + " channel(s), got " +
              std::to_string(image.channels()));
  const float* p = image.data();
  const std::size_t n = image.pixelCount() * static_cast<std::size_t>(image.channels());
  for (std::size_t i = 0; i < n; ++i) {
    if (!std::isfinite(p[i])) {
      const std::size_t px = i / static_cast<std::size_t>(image.channels());
      throw Error(ErrorCode::InvalidImage, what,
                  "non-finite value at pixel (" + std::to_string(px % image.width()) + ", " +
                      std::to_string(px / image.width()) + ")");
    }
  }
}

}  // namespace strand
