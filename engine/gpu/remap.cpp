// Remap on a GPU backend: one dispatch, one invocation per destination pixel.
#include "gpu/remap.hpp"

#include <cstdint>

namespace strand::gpu {

void encodeRemap(StageContext& ctx, const RemapParams& params) {
  const bool interleaved = params.layout == RemapMapLayout::Interleaved;
  const DeviceImage& src = ctx.input("image");
  const DeviceImage& mapX = ctx.input(interleaved ? "map" : "map_x");
  const DeviceImage& mapY = ctx.input(interleaved ? "map" : "map_y");
  const DeviceImage& dst = ctx.output("remapped");
  const auto u = [](int v) { return static_cast<std::uint32_t>(v); };
  Dispatch d{
      "remap",
      "bilinear",
      {src.buffer, mapX.buffer, mapY.buffer, dst.buffer},
      {ScalarArg::i32(src.width), ScalarArg::i32(src.height), ScalarArg::i32(dst.width),
       ScalarArg::i32(dst.height), ScalarArg::i32(params.channels), ScalarArg::i32(interleaved ? 2 : 1),
       ScalarArg::i32(interleaved ? 1 : 0), ScalarArg::i32(params.border == RemapBorder::Replicate ? 1 : 0),
       ScalarArg::f32(params.borderValue)},
      {u(dst.width), u(dst.height)},
      {16, 16}};
  ctx.commands().dispatch(d);
  ctx.commands().barrier();
}

}  // namespace strand::gpu
