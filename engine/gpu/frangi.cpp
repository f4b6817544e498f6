// Frangi on a GPU backend: per scale, rows -> cols -> response. The tap
// tables of every scale go up in one buffer; maxS holds one word per scale.
#include <cstdint>
#include <vector>

#include "gpu/frangi.hpp"

namespace strand::gpu {

// Outputs per invocation of the rows (along x) and cols (along y) entries:
// PIX and PIX_COLS in shaders/frangi.comp and kernels/frangi.cl.
constexpr int kPix = 4;
constexpr int kPixCols = 8;

void encodeFrangi(StageContext& ctx, const FrangiParams& params) {
  const int w = ctx.width(), h = ctx.height();
  const auto u = [](int v) { return static_cast<std::uint32_t>(v); };
  std::vector<float> taps;
  std::vector<int> offsets, radii;
  for (float s : params.sigmas) {
    const auto k = makeGaussianDerivativeKernels(s);
    offsets.push_back(static_cast<int>(taps.size()));
    radii.push_back(k.radius);
    taps.insert(taps.end(), k.taps.begin(), k.taps.end());
  }
  const std::size_t plane = static_cast<std::size_t>(w) * h * sizeof(float);
  Buffer tapBuf = ctx.scratch("taps", taps.size() * sizeof(float));
  Buffer rows = ctx.scratch("rows", 3 * plane);
  Buffer hess = ctx.scratch("hessian", 3 * plane);
  Buffer maxS = ctx.scratch("maxS", params.sigmas.size() * sizeof(std::uint32_t));
  const DeviceImage& src = ctx.input("image");
  const DeviceImage& vessel = ctx.output("vesselness");
  const DeviceImage& dir = ctx.output("direction");
  const DeviceImage& scale = ctx.output("scale");

  CommandList& cmd = ctx.commands();
  cmd.upload(tapBuf, taps.data(), taps.size() * sizeof(float));
  if (params.cAuto) cmd.fill(maxS, 0u);
  const float sign = params.polarity == Polarity::Bright ? 1.0f : -1.0f;
  for (std::size_t si = 0; si < params.sigmas.size(); ++si) {
    const int scaleIndex = static_cast<int>(si);
    const float sigma = params.sigmas[si];
    Dispatch rowsD{
        "frangi",
        "rows",
        {src.buffer, tapBuf, rows},
        {ScalarArg::i32(w), ScalarArg::i32(h), ScalarArg::i32(radii[si]), ScalarArg::i32(offsets[si])},
        {u((w + kPix - 1) / kPix), u(h)},
        {16, 16}};
    cmd.dispatch(rowsD);
    cmd.barrier();
    Dispatch colsD{
        "frangi",
        "cols",
        {rows, tapBuf, hess, maxS},
        {ScalarArg::i32(w), ScalarArg::i32(h), ScalarArg::i32(radii[si]), ScalarArg::i32(offsets[si]),
         ScalarArg::f32(sigma * sigma), ScalarArg::i32(scaleIndex), ScalarArg::i32(params.cAuto ? 1 : 0)},
        {u(w), u((h + kPixCols - 1) / kPixCols)},
        {16, 16}};
    cmd.dispatch(colsD);
    cmd.barrier();
    Dispatch respD{
        "frangi",
        "response",
        {hess, maxS, vessel.buffer, dir.buffer, scale.buffer},
        {ScalarArg::i32(w), ScalarArg::i32(h), ScalarArg::f32(params.beta), ScalarArg::f32(params.c),
         ScalarArg::i32(params.cAuto ? 1 : 0), ScalarArg::f32(sign), ScalarArg::i32(scaleIndex)},
        {u(w), u(h)},
        {16, 16}};
    cmd.dispatch(respD);
    cmd.barrier();
  }
}

}  // namespace strand::gpu
