#include <cmath>
#include <string>

#include "strand/error.hpp"
#include "strand/remap.hpp"

namespace strand {

void RemapParams::validate(int width, int height) const {
  const std::string ctx = "remap";
  require(border == RemapBorder::Constant || border == RemapBorder::Replicate, ErrorCode::InvalidArgument,
          ctx, "border must be constant or replicate");
  require(layout == RemapMapLayout::Interleaved || layout == RemapMapLayout::Separate,
          ErrorCode::InvalidArgument, ctx, "map layout must be interleaved or separate");
  require(std::isfinite(borderValue), ErrorCode::InvalidArgument, ctx,
          "borderValue must be finite, got " + std::to_string(borderValue));
  require(channels >= 1 && channels <= 4, ErrorCode::InvalidArgument, ctx,
          "channels must be 1..4, got " + std::to_string(channels));
  // Tap indices are 32-bit on every backend.
  require(static_cast<long long>(width) * height * channels < (1LL << 31), ErrorCode::InvalidArgument, ctx,
          "image of " + std::to_string(width) + "x" + std::to_string(height) + " is too large");
}

}  // namespace strand
