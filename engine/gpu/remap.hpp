// The remap stage on a GPU backend (vulkan and opencl share this sequence).
#pragma once

#include "strand/backend.hpp"
#include "strand/remap.hpp"
#include "strand/stage.hpp"

namespace strand::gpu {

// Records dst = src(map). With the interleaved layout mapX and mapY are the
// same 2-channel image; with the separate layout two 1-channel images.
void encodeRemap(CommandList& cmd, const DeviceImage& src, const DeviceImage& mapX, const DeviceImage& mapY,
                 const DeviceImage& dst, const RemapParams& params);

}  // namespace strand::gpu
