// Brox optical flow on a GPU backend: the pass sequence of
// cpu::opticalFlow (engine/cpu/optical_flow.cpp), recorded as dispatches of
// shaders/optical_flow.comp / kernels/optical_flow.cl. Every buffer stays on
// the device for the whole pyramid: the frames go in, the flow comes out,
// nothing in between returns to the host.
#include "gpu/optical_flow.hpp"

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace strand::gpu {
namespace {

constexpr const char* kProgram = "optical_flow";

std::uint32_t u32(int v) {
  return static_cast<std::uint32_t>(v);
}

// Records one dispatch over a w x h grid and the barrier after it.
void run(CommandList& cmd, const char* entry, std::vector<Buffer> buffers, std::vector<ScalarArg> scalars,
         int w, int h) {
  Dispatch d{kProgram, entry, std::move(buffers), std::move(scalars), {u32(w), u32(h)}, {16, 16}};
  cmd.dispatch(d);
  cmd.barrier();
}

}  // namespace

void encodeOpticalFlow(StageContext& ctx, const FlowParams& params) {
  const std::vector<FlowLevel> levels = flowPyramid(params, ctx.width(), ctx.height());
  const int nl = static_cast<int>(levels.size());
  const std::size_t n0 = static_cast<std::size_t>(ctx.width()) * ctx.height();
  const std::size_t f = sizeof(float);
  const ScalarArg mirror = ScalarArg::i32(params.border == FlowBorder::Mirror ? 1 : 0);
  CommandList& cmd = ctx.commands();

  std::vector<Buffer> pyr[2];
  for (int k = 0; k < nl; ++k) {
    const std::size_t n = static_cast<std::size_t>(levels[k].width) * levels[k].height;
    pyr[0].push_back(ctx.scratch("I1_" + std::to_string(k), n * f));
    pyr[1].push_back(ctx.scratch("I2_" + std::to_string(k), n * f));
  }
  Buffer tmp = ctx.scratch("tmp", n0 * f), tmp2 = ctx.scratch("tmp2", n0 * f);
  Buffer grad1 = ctx.scratch("grad1", 2 * n0 * f), grad2 = ctx.scratch("grad2", 5 * n0 * f);
  Buffer terms = ctx.scratch("terms", 8 * n0 * f), coef = ctx.scratch("coef", 8 * n0 * f);
  Buffer flow = ctx.scratch("flowA", 2 * n0 * f), other = ctx.scratch("flowB", 2 * n0 * f);
  Buffer dflow = ctx.scratch("dflow", 2 * n0 * f);

  const std::vector<float> pre = flowGaussianTaps(params.presmooth);
  const std::vector<float> aa = flowGaussianTaps(flowAntiAliasSigma(params.eta));
  Buffer preTaps = ctx.scratch("taps_presmooth", pre.size() * f),
         aaTaps = ctx.scratch("taps_antialias", aa.size() * f);
  cmd.upload(preTaps, pre.data(), pre.size() * f);
  cmd.upload(aaTaps, aa.data(), aa.size() * f);
  const ScalarArg preR = ScalarArg::i32(static_cast<int>(pre.size() / 2));
  const ScalarArg aaR = ScalarArg::i32(static_cast<int>(aa.size() / 2));

  // Pyramid: pre-smoothing at full size, then blur + resample per level.
  const Buffer frames[2] = {ctx.input("previous").buffer, ctx.input("image").buffer};
  const int w0 = ctx.width(), h0 = ctx.height();
  for (int fr = 0; fr < 2; ++fr) {
    const ScalarArg W = ScalarArg::i32(w0), H = ScalarArg::i32(h0);
    run(cmd, "blur_rows", {frames[fr], preTaps, tmp}, {W, H, preR, mirror}, w0, h0);
    run(cmd, "blur_cols", {tmp, preTaps, pyr[fr][0]}, {W, H, preR, mirror}, w0, h0);
    for (int k = 1; k < nl; ++k) {
      const FlowLevel& up = levels[k - 1];
      const FlowLevel& lv = levels[k];
      const ScalarArg Wu = ScalarArg::i32(up.width), Hu = ScalarArg::i32(up.height);
      run(cmd, "blur_rows", {pyr[fr][k - 1], aaTaps, tmp}, {Wu, Hu, aaR, mirror}, up.width, up.height);
      run(cmd, "blur_cols", {tmp, aaTaps, tmp2}, {Wu, Hu, aaR, mirror}, up.width, up.height);
      run(cmd, "downsample", {tmp2, pyr[fr][k]},
          {Wu, Hu, ScalarArg::i32(lv.width), ScalarArg::i32(lv.height)}, lv.width, lv.height);
    }
  }

  const ScalarArg gamma = ScalarArg::f32(params.gamma);
  const ScalarArg eps2 = ScalarArg::f32(params.epsilon * params.epsilon);
  const ScalarArg alpha = ScalarArg::f32(params.alpha);
  const ScalarArg omega = ScalarArg::f32(params.omega);
  for (int k = nl - 1; k >= 0; --k) {
    const int w = levels[k].width, h = levels[k].height;
    const ScalarArg W = ScalarArg::i32(w), H = ScalarArg::i32(h);
    if (k == nl - 1) {
      cmd.fill(flow, 0u);
    } else {
      const FlowLevel& c = levels[k + 1];
      run(cmd, "upsample", {flow, other}, {ScalarArg::i32(c.width), ScalarArg::i32(c.height), W, H}, w, h);
      std::swap(flow, other);
    }
    run(cmd, "gradient", {pyr[0][k], grad1}, {W, H, mirror}, w, h);
    run(cmd, "gradient", {pyr[1][k], grad2}, {W, H, mirror}, w, h);
    run(cmd, "hessian", {grad2}, {W, H, mirror}, w, h);
    for (int outer = 0; outer < params.outerIterations; ++outer) {
      run(cmd, "warp", {pyr[0][k], pyr[1][k], grad1, grad2, flow, terms}, {W, H}, w, h);
      cmd.fill(dflow, 0u);
      cmd.barrier();
      for (int inner = 0; inner < params.innerIterations; ++inner) {
        run(cmd, "robust", {terms, flow, dflow, coef}, {W, H, gamma, eps2, mirror}, w, h);
        run(cmd, "smoothness", {flow, coef}, {W, H, alpha}, w, h);
        for (int it = 0; it < params.sorIterations; ++it) {
          for (int parity = 0; parity < 2; ++parity) {
            run(cmd, "sor", {coef, dflow}, {W, H, omega, ScalarArg::i32(parity)}, (w + 1) / 2, h);
          }
        }
      }
      run(cmd, "update", {flow, dflow}, {W, H}, w, h);
    }
  }
  run(cmd, "pack", {flow, ctx.output("flow").buffer}, {ScalarArg::i32(w0), ScalarArg::i32(h0)}, w0, h0);
}

}  // namespace strand::gpu
