// The Brox optical-flow dispatch sequence shared by the vulkan and opencl
// backends (programs shaders/optical_flow.comp / kernels/optical_flow.cl).
#pragma once

#include "strand/optical_flow.hpp"
#include "strand/stage.hpp"

namespace strand::gpu {

// Reads ctx.input("previous") and ctx.input("image"), writes "flow".
void encodeOpticalFlow(StageContext& ctx, const FlowParams& params);

}  // namespace strand::gpu
