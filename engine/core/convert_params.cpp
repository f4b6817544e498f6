#include <string>

#include "strand/convert.hpp"
#include "strand/error.hpp"

namespace strand {

std::size_t ConvertParams::rowBytes(int width) const {
  return static_cast<std::size_t>(width > 0 ? width : 0) * channelsOf(layout) * bytesPerSample(type);
}

std::size_t ConvertParams::rawBytes(int width, int height) const {
  if (width <= 0 || height <= 0) return 0;
  const std::size_t span = static_cast<std::size_t>(height - 1) * stride(width) + rowBytes(width);
  return (span + 3) / 4 * 4;
}

void ConvertParams::validate(int width, int height) const {
  const std::string ctx = "convert";
  // bytesPerSample / channelsOf throw InvalidArgument for values outside the
  // enums (a C or Python caller can pass any integer).
  const std::size_t sample = bytesPerSample(type);
  channelsOf(layout);
  require(strideBytes % sample == 0, ErrorCode::InvalidArgument, ctx,
          "strideBytes " + std::to_string(strideBytes) + " is not a multiple of the " +
              std::to_string(sample) + "-byte " + toString(type) + " sample");
  if (width <= 0 || height <= 0) return;
  require(stride(width) >= rowBytes(width), ErrorCode::InvalidArgument, ctx,
          "strideBytes " + std::to_string(strideBytes) + " is shorter than a row (" +
              std::to_string(rowBytes(width)) + " bytes)");
  // Byte offsets are 32-bit signed ints in the programs.
  require(rawBytes(width, height) < (std::size_t{1} << 31), ErrorCode::InvalidArgument, ctx,
          "a frame of " + std::to_string(rawBytes(width, height)) + " bytes is too large (2 GiB at most)");
}

ConvertParams convertParamsOf(const ImageView& view) {
  ConvertParams p;
  p.type = view.type;
  p.layout = view.layout;
  p.strideBytes = view.stride();
  return p;
}

}  // namespace strand
