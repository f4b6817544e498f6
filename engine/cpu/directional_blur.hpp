// cpu implementation of the directional blur stage.
#pragma once

#include "strand/directional_blur.hpp"

namespace strand::cpu {

// src, dst: w*h*2 interleaved vector fields.
void directionalBlur(const float* src, float* dst, int width, int height, const BlurParams& params);

}  // namespace strand::cpu
