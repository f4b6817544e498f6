// The reproject stage on a GPU backend (vulkan and opencl share this sequence).
#pragma once

#include "strand/backend.hpp"
#include "strand/reproject.hpp"
#include "strand/stage.hpp"

namespace strand::gpu {

// Records xyz (3 ch) and valid (1 ch) from disparity (1 ch).
void encodeReproject(CommandList& cmd, const DeviceImage& disparity, const ReprojectParams& params,
                     const DeviceImage& xyz, const DeviceImage& valid);

}  // namespace strand::gpu
