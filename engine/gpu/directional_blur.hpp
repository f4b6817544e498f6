// The directional blur stage on a GPU backend (vulkan and opencl share this
// sequence).
#pragma once

#include "strand/directional_blur.hpp"
#include "strand/stage.hpp"

namespace strand::gpu {

// Reads "direction", writes "blurred_direction".
void encodeDirectionalBlur(StageContext& ctx, const BlurParams& params);

}  // namespace strand::gpu
