// Host-side float32 image with interleaved channels. This is what callers
// hand to the engine and what they get back; device images mirror its layout.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace strand {

class Image {
 public:
  Image() = default;
  Image(int width, int height, int channels, float fill = 0.0f);

  int width() const noexcept { return width_; }
  int height() const noexcept { return height_; }
  int channels() const noexcept { return channels_; }
  bool empty() const noexcept { return data_.empty(); }
  std::size_t pixelCount() const noexcept {
    return static_cast<std::size_t>(width_) * static_cast<std::size_t>(height_);
  }
  std::size_t bytes() const noexcept { return data_.size() * sizeof(float); }

  float* data() noexcept { return data_.data(); }
  const float* data() const noexcept { return data_.data(); }
  float* row(int y) noexcept { return data_.data() + static_cast<std::size_t>(y) * width_ * channels_; }
  const float* row(int y) const noexcept {
    return data_.data() + static_cast<std::size_t>(y) * width_ * channels_;
  }
  float& at(int x, int y, int c = 0) noexcept {
    return data_[(static_cast<std::size_t>(y) * width_ + x) * channels_ + c];
  }
  float at(int x, int y, int c = 0) const noexcept {
    return data_[(static_cast<std::size_t>(y) * width_ + x) * channels_ + c];
  }

 private:
  int width_ = 0;
  int height_ = 0;
  int channels_ = 0;
  std::vector<float> data_;
};

// Throws InvalidImage when the image is empty, has the wrong channel count,
// or holds NaN/Inf. `what` names the image in the message.
void validateImage(const Image& image, int expectedChannels, const std::string& what);

}  // namespace strand
