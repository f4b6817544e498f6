// The reproject stage on a GPU backend (vulkan and opencl share this sequence).
#pragma once

#include "strand/reproject.hpp"
#include "strand/stage.hpp"

namespace strand::gpu {

// Records "xyz" (3 ch) and "xyz_valid" (1 ch) from "disparity" (1 ch).
void encodeReproject(StageContext& ctx, const ReprojectParams& params);

}  // namespace strand::gpu
