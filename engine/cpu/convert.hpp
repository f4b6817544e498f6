// cpu implementation of the convert stage; the reference the GPU backends are
// checked against (same word reads and arithmetic as shaders/convert.comp).
#pragma once

#include <cstdint>

#include "strand/convert.hpp"

namespace strand::cpu {

// raw: the caller's rows as 32-bit words (params.rawBytes(width, height)
// bytes); dst: width*height floats.
void convert(const std::uint32_t* raw, float* dst, int width, int height, const ConvertParams& params);

}  // namespace strand::cpu
