// The Middlebury colour coding of a flow field (Baker et al., IJCV 2011):
// hue is the direction, saturation the magnitude relative to maxMagnitude,
// on the 55-colour wheel of the benchmark's colorcode.cpp. In the engine,
// with no OpenCV, so that host/io's pictures and the GStreamer plugin's
// frames are drawn by one piece of code.
#pragma once

#include <cstddef>
#include <cstdint>

#include "strand/image.hpp"

namespace strand {

// False for the Middlebury "unknown" marker (|u| or |v| > 1e9) and for
// non-finite components.
bool isKnownFlow(float u, float v);

enum class ColourOrder { Rgb, Bgr };

// Draws a 2-channel flow (u, v in pixels) into 8-bit pixels of pixelBytes
// (3, or 4 with the 4th byte set to 255) bytes each, rows strideBytes apart.
// maxMagnitude <= 0 scales by the field's largest known magnitude; unknown
// flow is black.
void drawFlowColourWheel(const Image& flow, float maxMagnitude, ColourOrder order, int pixelBytes,
                         std::uint8_t* dst, std::size_t strideBytes);

}  // namespace strand
