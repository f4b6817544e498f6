// cpu implementation of the directional blur stage.
#pragma once

#include <cstddef>

#include "strand/directional_blur.hpp"

namespace strand::cpu {

// src, dst: w*h*2 interleaved vector fields. This form allocates its scratch.
void directionalBlur(const float* src, float* dst, int width, int height, const BlurParams& params);
// The same with the caller's scratch of directionalBlurScratchFloats floats
// (the padded field), so a stream reuses it frame after frame.
void directionalBlur(const float* src, float* dst, int width, int height, const BlurParams& params,
                     float* scratch);
std::size_t directionalBlurScratchFloats(int width, int height, const BlurParams& params);

}  // namespace strand::cpu
