#include "image_view.hpp"

namespace strand::capi {

// The C and C++ enums share their values; the engine checks the range.
static_assert(STRAND_PIXEL_U8 == static_cast<int>(PixelType::U8));
static_assert(STRAND_PIXEL_U16 == static_cast<int>(PixelType::U16));
static_assert(STRAND_PIXEL_F32 == static_cast<int>(PixelType::F32));
static_assert(STRAND_LAYOUT_GREY == static_cast<int>(PixelLayout::Grey));
static_assert(STRAND_LAYOUT_BGR == static_cast<int>(PixelLayout::BGR));
static_assert(STRAND_LAYOUT_RGB == static_cast<int>(PixelLayout::RGB));
static_assert(STRAND_LAYOUT_BGRA == static_cast<int>(PixelLayout::BGRA));
static_assert(STRAND_LAYOUT_RGBA == static_cast<int>(PixelLayout::RGBA));

ImageView toEngine(const strand_image_view& view) {
  ImageView v;
  v.data = view.data;
  v.width = view.width;
  v.height = view.height;
  v.type = static_cast<PixelType>(view.type);
  v.layout = static_cast<PixelLayout>(view.layout);
  v.strideBytes = view.stride_bytes;
  return v;
}

}  // namespace strand::capi
