// A non-owning view of a caller's frame: 8-bit, 16-bit or float samples,
// grey or colour, with an explicit row stride. This is how embedding code
// (C, Python, GStreamer, a capture SDK) hands frames to the engine without
// first building a float Image. The engine's own images are 1-channel float;
// toGreyImage() is the host reference of the conversion every path applies.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

#include "strand/image.hpp"

namespace strand {

enum class PixelType : std::int32_t { U8, U16, F32 };
// Channel order in memory. 4-channel layouts ignore the 4th sample (alpha or
// padding, as GStreamer's BGRx / RGBx).
enum class PixelLayout : std::int32_t { Grey, BGR, RGB, BGRA, RGBA };

const char* toString(PixelType type);
const char* toString(PixelLayout layout);
std::size_t bytesPerSample(PixelType type);
int channelsOf(PixelLayout layout);

struct ImageView {
  const void* data = nullptr;  // first sample of row 0; not owned
  int width = 0;
  int height = 0;
  PixelType type = PixelType::F32;
  PixelLayout layout = PixelLayout::Grey;
  // Bytes from the start of one row to the next; 0 means tightly packed.
  std::size_t strideBytes = 0;

  std::size_t rowBytes() const {
    return static_cast<std::size_t>(width) * channelsOf(layout) * bytesPerSample(type);
  }
  std::size_t stride() const { return strideBytes ? strideBytes : rowBytes(); }
};

// Throws InvalidImage for a null pointer, a non-positive size, a stride
// shorter than a row or not a multiple of the sample size; `what` names the
// frame in the message.
void validateImageView(const ImageView& view, const std::string& what);

// The conversion, on the host: samples scaled to [0, 1] (U8 / 255,
// U16 / 65535, F32 as is), colour to BT.601 luma 0.299 R + 0.587 G + 0.114 B
// (as cv::cvtColor and io::toGrey). Throws InvalidImage for non-finite float
// samples (naming the pixel), and what validateImageView throws.
Image toGreyImage(const ImageView& view, const std::string& what = "image view");

// A view of an engine image (1..4 float channels map to Grey only for 1).
ImageView viewOf(const Image& image);

}  // namespace strand
