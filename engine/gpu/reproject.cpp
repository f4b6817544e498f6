// Reprojection on a GPU backend: one dispatch; Q travels as 16 scalars
// (76 bytes of push constants with the rest, under Vulkan's 128).
#include "gpu/reproject.hpp"

#include <cstdint>

namespace strand::gpu {

void encodeReproject(CommandList& cmd, const DeviceImage& disparity, const ReprojectParams& params,
                     const DeviceImage& xyz, const DeviceImage& valid) {
  Dispatch d{"reproject",
             "xyz",
             {disparity.buffer, xyz.buffer, valid.buffer},
             {ScalarArg::i32(disparity.width), ScalarArg::i32(disparity.height)},
             {static_cast<std::uint32_t>(disparity.width), static_cast<std::uint32_t>(disparity.height)},
             {16, 16}};
  for (double q : params.q) d.scalars.push_back(ScalarArg::f32(static_cast<float>(q)));
  d.scalars.push_back(ScalarArg::f32(params.minDisparity));
  cmd.dispatch(d);
  cmd.barrier();
}

}  // namespace strand::gpu
