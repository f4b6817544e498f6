// The remap stage on a GPU backend (vulkan and opencl share this sequence).
#pragma once

#include "strand/remap.hpp"
#include "strand/stage.hpp"

namespace strand::gpu {

// Records "remapped" = "image"(map). With the interleaved layout the map is
// the 2-channel port "map"; with the separate layout "map_x" and "map_y".
void encodeRemap(StageContext& ctx, const RemapParams& params);

}  // namespace strand::gpu
