// The Middlebury colour coding of a flow field (Baker et al., IJCV 2011),
// the same wheel as host/io's flowColourWheel, written here into a 4-byte
// RGBx / BGRx frame so that the plugin needs no OpenCV.
#pragma once

#include <cstddef>
#include <cstdint>

#include "strand/image.hpp"

namespace strand::gst {

// flow: 2 channels (u, v) in pixels. maxMagnitude <= 0 scales by the
// frame's largest motion. The 4th byte of each pixel is set to 255.
void drawFlowColourWheel(const Image& flow, float maxMagnitude, bool bgr, std::uint8_t* dst,
                         std::size_t strideBytes);

}  // namespace strand::gst
