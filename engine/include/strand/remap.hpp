// Geometric remap with bilinear interpolation: dst(x, y) = src(map(x, y)),
// the device half of rectification and undistortion (issue 4, section 2).
// This is the stage's one host-side description: its parameters, their
// defaults and their validation, shared by the cpu, vulkan and opencl
// implementations (engine/cpu/remap.cpp, engine/gpu/remap.cpp,
// shaders/remap.comp, kernels/remap.cl, engine/stages/remap_stage.cpp).
//
// Conventions (those of cv::remap with INTER_LINEAR): map(x, y) holds the
// source coordinates (sx, sy) of destination pixel (x, y); integer source
// coordinates are pixel centres, (0, 0) the centre of the top-left pixel.
// With x0 = floor(sx), fx = sx - x0 (likewise y):
//   dst = (1-fy) ((1-fx) s(x0,y0) + fx s(x0+1,y0)) + fy ((1-fx) s(x0,y0+1) + fx s(x0+1,y0+1))
// Each of the four taps that falls outside the source is resolved on its own
// by the border rule. A non-finite map coordinate yields borderValue in both
// modes (the pipeline already rejects non-finite input maps).
#pragma once

#include <memory>

#include "strand/stage.hpp"

namespace strand {

enum class RemapBorder {
  Constant,   // taps outside the source read borderValue (cv::BORDER_CONSTANT)
  Replicate,  // taps outside the source read the nearest edge pixel (cv::BORDER_REPLICATE)
};

enum class RemapMapLayout {
  Interleaved,  // one 2-channel port "map" holding (sx, sy), like CV_32FC2
  Separate,     // two 1-channel ports "map_x" and "map_y", like CV_32FC1 pairs
};

struct RemapParams {
  RemapBorder border = RemapBorder::Constant;
  float borderValue = 0.0f;  // Constant only; must be finite
  RemapMapLayout layout = RemapMapLayout::Interleaved;
  int channels = 1;  // channels of "image" and "remapped", 1..4

  // Throws InvalidArgument naming the offending parameter.
  void validate(int width = 0, int height = 0) const;
};

// in: "image" (channels) and "map" (2 ch) or "map_x" + "map_y" (1 ch each);
// out: "remapped" (channels). Source and destination share the frame size.
std::unique_ptr<Stage> makeRemapStage(const RemapParams& params);

}  // namespace strand
