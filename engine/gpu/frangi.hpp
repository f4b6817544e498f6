// The Frangi stage on a GPU backend (vulkan and opencl share this sequence:
// same programs, same argument order, same local sizes).
#pragma once

#include "strand/frangi.hpp"
#include "strand/stage.hpp"

namespace strand::gpu {

// Reads "image", writes "vesselness", "direction" and "scale".
void encodeFrangi(StageContext& ctx, const FrangiParams& params);

}  // namespace strand::gpu
