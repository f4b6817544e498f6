// Middlebury .flo optical-flow files: the float32 tag 202021.25, int32
// width, int32 height, then width*height (u, v) pairs of little-endian
// float32 in row-major order. A component above 1e9 in magnitude marks
// unknown flow (kept as read; see isKnownFlow).
#pragma once

#include <string>

#include "strand/flow_colour.hpp"
#include "strand/image.hpp"

namespace strand::io {

// Reads a .flo file into a 2-channel image (u right, v down). Throws Io
// naming the problem for a missing, corrupt or truncated file.
Image readFlo(const std::string& path);
// Writes a 2-channel image as .flo. Throws InvalidImage for another channel
// count and Io when the file cannot be written.
void writeFlo(const std::string& path, const Image& flow);

// The Middlebury "unknown" test, from the engine (strand/flow_colour.hpp).
using strand::isKnownFlow;

}  // namespace strand::io
