// Convert on a GPU backend: one dispatch, one invocation per pixel.
#include "gpu/convert.hpp"

#include <cstdint>

namespace strand::gpu {

void encodeConvert(StageContext& ctx, const ConvertParams& params) {
  const DeviceImage& raw = ctx.input("raw");
  const DeviceImage& dst = ctx.output("image");
  const bool bgr = params.layout == PixelLayout::BGR || params.layout == PixelLayout::BGRA;
  const auto u = [](int v) { return static_cast<std::uint32_t>(v); };
  Dispatch d{
      "convert",
      "grey",
      {raw.buffer, dst.buffer},
      {ScalarArg::i32(dst.width), ScalarArg::i32(dst.height),
       ScalarArg::i32(static_cast<std::int32_t>(params.stride(dst.width))),
       ScalarArg::i32(static_cast<std::int32_t>(params.type)),
       ScalarArg::i32(static_cast<std::int32_t>(bytesPerSample(params.type))),
       ScalarArg::i32(channelsOf(params.layout)), ScalarArg::i32(bgr ? 2 : 0), ScalarArg::i32(bgr ? 0 : 2),
       // The same float reciprocal as toGreyImage() and the cpu path.
       ScalarArg::f32(params.type == PixelType::U8 ? 1.0f / 255.0f : 1.0f / 65535.0f)},
      {u(dst.width), u(dst.height)},
      {16, 16}};
  ctx.commands().dispatch(d);
  ctx.commands().barrier();
}

}  // namespace strand::gpu
