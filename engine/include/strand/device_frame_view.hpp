// A caller's raw frame that is already in device memory: the same
// description as an ImageView (sample type, layout, row stride), with a
// Buffer of the pipeline's backend in place of the host pointer, e.g. one
// from vulkan::wrapBuffer or opencl::wrapBuffer. Pipeline::submit converts it
// on the device with the convert stage (strand/convert.hpp), no host copy.
#pragma once

#include <cstddef>

#include "strand/backend.hpp"
#include "strand/image_view.hpp"

namespace strand {

struct DeviceFrameView {
  // Row y starts at byte y * stride; the buffer holds at least
  // ConvertParams::rawBytes(width, height) bytes (the rows padded to a
  // multiple of 4 bytes).
  Buffer buffer;
  int width = 0;
  int height = 0;
  PixelType type = PixelType::U8;
  PixelLayout layout = PixelLayout::Grey;
  std::size_t strideBytes = 0;  // 0 means tightly packed
};

}  // namespace strand
