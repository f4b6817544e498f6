// Reprojection on a GPU backend: one dispatch; Q travels as 16 scalars
// (76 bytes of push constants with the rest, under Vulkan's 128).
#include "gpu/reproject.hpp"

#include <cstdint>

namespace strand::gpu {

void encodeReproject(StageContext& ctx, const ReprojectParams& params) {
  const DeviceImage& disparity = ctx.input("disparity");
  Dispatch d{"reproject",
             "xyz",
             {disparity.buffer, ctx.output("xyz").buffer, ctx.output("xyz_valid").buffer},
             {ScalarArg::i32(disparity.width), ScalarArg::i32(disparity.height)},
             {static_cast<std::uint32_t>(disparity.width), static_cast<std::uint32_t>(disparity.height)},
             {16, 16}};
  for (double q : params.q) d.scalars.push_back(ScalarArg::f32(static_cast<float>(q)));
  d.scalars.push_back(ScalarArg::f32(params.minDisparity));
  ctx.commands().dispatch(d);
  ctx.commands().barrier();
}

}  // namespace strand::gpu
