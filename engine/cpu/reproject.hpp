// cpu implementation of the reproject stage, in float like the GPU kernels
// (same formulas and order as shaders/reproject.comp).
#pragma once

#include "strand/reproject.hpp"

namespace strand::cpu {

// disparity: width*height; xyz: width*height*3; valid: width*height.
void reproject(const float* disparity, int width, int height, const ReprojectParams& params, float* xyz,
               float* valid);

}  // namespace strand::cpu
