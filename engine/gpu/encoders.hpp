// The dispatch sequences of each stage, shared by the vulkan and opencl
// backends: same programs, same argument order, same local sizes.
#pragma once

#include "strand/directional_blur.hpp"
#include "strand/frangi.hpp"
#include "strand/stage.hpp"

namespace strand::gpu {

// Reads ctx.input("image"), writes "vesselness", "direction", "scale".
void encodeFrangi(StageContext& ctx, const FrangiParams& params);
// Reads ctx.input("direction"), writes "blurred_direction".
void encodeDirectionalBlur(StageContext& ctx, const BlurParams& params);

}  // namespace strand::gpu
