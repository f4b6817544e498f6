#include <cstdint>
#include <vector>

#include "gpu/directional_blur.hpp"

namespace strand::gpu {

// Pixels per invocation along x: PIX in shaders/directional_blur.comp and
// kernels/directional_blur.cl.
constexpr int kPix = 4;

void encodeDirectionalBlur(StageContext& ctx, const BlurParams& params) {
  const int w = ctx.width(), h = ctx.height();
  const std::vector<float> window = makeBlurWindow(params.sigma);
  Buffer win = ctx.scratch("window", window.size() * sizeof(float));
  CommandList& cmd = ctx.commands();
  cmd.upload(win, window.data(), window.size() * sizeof(float));
  Dispatch d{"directional_blur",
             params.mode == BlurMode::Sign ? "sign" : "tensor",
             {ctx.input("direction").buffer, win, ctx.output("blurred_direction").buffer},
             {ScalarArg::i32(w), ScalarArg::i32(h), ScalarArg::i32(BlurParams::radiusFor(params.sigma))},
             {static_cast<std::uint32_t>((w + kPix - 1) / kPix), static_cast<std::uint32_t>(h)},
             {16, 16}};
  cmd.dispatch(d);
  cmd.barrier();
}

}  // namespace strand::gpu
