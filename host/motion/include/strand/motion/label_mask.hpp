// A binary per-pixel label (0 static, 1 moving) and its PNG form. The motion
// code keeps labels as bytes rather than float Images so a label can never
// hold anything but 0 or 1.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace strand::motion {

class LabelMask {
 public:
  LabelMask() = default;
  LabelMask(int width, int height, std::uint8_t fill = 0);

  int width() const noexcept { return width_; }
  int height() const noexcept { return height_; }
  bool empty() const noexcept { return labels_.empty(); }
  std::size_t pixelCount() const noexcept { return labels_.size(); }
  // Pixel (x, y): x is the column, y the row.
  bool at(int x, int y) const noexcept { return labels_[index(x, y)] != 0; }
  void set(int x, int y, bool on) noexcept { labels_[index(x, y)] = on ? 1 : 0; }
  // Number of pixels labelled 1.
  std::size_t count() const noexcept;

 private:
  std::size_t index(int x, int y) const noexcept {
    return static_cast<std::size_t>(y) * static_cast<std::size_t>(width_) + static_cast<std::size_t>(x);
  }
  int width_ = 0;
  int height_ = 0;
  std::vector<std::uint8_t> labels_;
};

// |A and B| / |A or B|; 1 when both are empty. Throws InvalidImage on a size
// mismatch.
double intersectionOverUnion(const LabelMask& a, const LabelMask& b);

// 8-bit PNG (or any format OpenCV writes): 255 for 1, 0 for 0. Throws Io.
void writeMaskPicture(const std::string& path, const LabelMask& mask);
// Any picture OpenCV reads; a pixel is 1 when its grey value is >= 0.5 of
// full scale. Throws Io when unreadable.
LabelMask readMaskPicture(const std::string& path);

}  // namespace strand::motion
