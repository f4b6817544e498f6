// The convert stage on a GPU backend (vulkan and opencl share this sequence).
#pragma once

#include "strand/convert.hpp"
#include "strand/stage.hpp"

namespace strand::gpu {

// Records "image" = the grey conversion of the bytes in "raw".
void encodeConvert(StageContext& ctx, const ConvertParams& params);

}  // namespace strand::gpu
