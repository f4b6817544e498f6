// cpu implementation of the remap stage; the reference the GPU backends are
// checked against (same tap order and arithmetic as shaders/remap.comp).
#pragma once

#include "strand/remap.hpp"

namespace strand::cpu {

struct RemapImages {
  const float* src;  // srcWidth*srcHeight*channels, interleaved
  int srcWidth, srcHeight;
  const float* mapX;  // source x of destination pixel i at mapX[i * mapStride]
  const float* mapY;  // source y at mapY[i * mapStride]
  int mapStride;      // 2 for an interleaved (sx, sy) map (mapY = mapX + 1), 1 for separate maps
  float* dst;         // width*height*channels
  int width, height;
};

void remap(const RemapImages& images, const RemapParams& params);

}  // namespace strand::cpu
