// The Brox flow one pass at a time: the cpu passes (cpu::flow_pass, the
// reference) against hand-computed values on tiny images, then each GPU entry
// of shaders/optical_flow.comp / kernels/optical_flow.cl against the cpu pass
// on every pyramid level of non-square odd frames, every pixel. The whole
// flow (optical_flow_backends_test) averages over many pixels and passes; a
// wrong resampling ratio on one axis moves its mean by 1e-5 px only.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "cpu/optical_flow.hpp"
#include "strand/backend.hpp"
#include "strand/eval/tolerances.hpp"
#include "strand/optical_flow.hpp"
#include "support/test_support.hpp"

using namespace strand;
using namespace strand::test;

namespace {

using Plane = std::vector<float>;

// x + 10 y: bilinear resampling of it is exact up to rounding.
Plane ramp(int w, int h) {
  Plane p(static_cast<std::size_t>(w) * h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) p[static_cast<std::size_t>(y) * w + x] = static_cast<float>(x + 10 * y);
  return p;
}

// Values in [0, 1) that differ from pixel to pixel (a fixed LCG), so any
// wrong tap or coordinate shows.
Plane noise(std::size_t n, unsigned seed) {
  Plane p(n);
  for (auto& v : p) {
    seed = seed * 1664525u + 1013904223u;
    v = static_cast<float>(seed >> 8) / 16777216.0f;
  }
  return p;
}

// One-hot taps of radius 2: dst(x) = src(border(x + k - 2)).
std::vector<float> shiftTaps(int k) {
  std::vector<float> t(5, 0.0f);
  t[static_cast<std::size_t>(k)] = 1.0f;
  return t;
}

Plane cpuBlurRows(const Plane& src, int w, int h, const std::vector<float>& taps, bool mirror) {
  Plane dst(src.size());
  cpu::flow_pass::blurRows(src.data(), dst.data(), w, h, taps, mirror);
  return dst;
}

Plane cpuBlurCols(const Plane& src, int w, int h, const std::vector<float>& taps, bool mirror) {
  Plane dst(src.size());
  cpu::flow_pass::blurCols(src.data(), dst.data(), w, h, taps, mirror);
  return dst;
}

// The source coordinate of destination pixel i's centre (resampleCoord).
double centre(int i, int ns, int nd) {
  return std::clamp((i + 0.5) * ns / nd - 0.5, 0.0, ns - 1.0);
}

// A float result against its value computed in double, within a float
// rounding budget: the coordinates carry ~1 ulp of the size (x + 10 y
// reaches 240 here), far below the 0.02+ px a wrong ratio or centre moves
// them by.
::testing::AssertionResult nearDouble(float got, double want) {
  if (std::fabs(got - want) <= 1e-6 * (1.0 + std::fabs(want))) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << got << " instead of " << want;
}

// Runs one GPU entry of optical_flow over a gw x gh grid: the inputs bind
// first, in order, then one output buffer of outFloats.
Plane runGpu(Backend& be, const char* entry, const std::vector<Plane>& inputs, std::size_t outFloats,
             std::vector<ScalarArg> scalars, int gw, int gh) {
  auto cmd = be.createCommandList();
  std::vector<Buffer> buffers;
  for (const Plane& in : inputs) {
    buffers.push_back(be.createBuffer(in.size() * sizeof(float)));
    cmd->upload(buffers.back(), in.data(), in.size() * sizeof(float));
  }
  buffers.push_back(be.createBuffer(outFloats * sizeof(float)));
  const Buffer out = buffers.back();
  cmd->barrier();
  cmd->dispatch(Dispatch{"optical_flow",
                         entry,
                         std::move(buffers),
                         std::move(scalars),
                         {static_cast<std::uint32_t>(gw), static_cast<std::uint32_t>(gh)},
                         {16, 16}});
  cmd->barrier();
  Plane got(outFloats);
  cmd->download(out, got.data(), outFloats * sizeof(float));
  cmd->submit();
  cmd->wait();
  return got;
}

// max |a - b| over every element, relative to max(1, max |a|).
double relativeDiff(const Plane& ref, const Plane& got) {
  EXPECT_EQ(ref.size(), got.size());
  double d = 0.0, scale = 1.0;
  for (std::size_t i = 0; i < ref.size() && i < got.size(); ++i) {
    d = std::max(d, static_cast<double>(std::fabs(ref[i] - got[i])));
    scale = std::max(scale, static_cast<double>(std::fabs(ref[i])));
  }
  return d / scale;
}

std::vector<BackendKind> gpuBackends() {
  std::vector<BackendKind> out;
  for (BackendKind k : availableBackends())
    if (k != BackendKind::Cpu) out.push_back(k);
  return out;
}

ScalarArg i32(int v) {
  return ScalarArg::i32(v);
}

}  // namespace

// Clamp repeats the edge pixel (aa|abc); mirror reflects about it (cb|abc),
// the edge itself not repeated. A 5-pixel ramp 0..4 shifted by two each way.
TEST(FlowPassesCpu, BlurBordersAreHandComputed) {
  const Plane row{0, 1, 2, 3, 4};
  EXPECT_EQ(cpuBlurRows(row, 5, 1, shiftTaps(0), false), (Plane{0, 0, 0, 1, 2}));
  EXPECT_EQ(cpuBlurRows(row, 5, 1, shiftTaps(4), false), (Plane{2, 3, 4, 4, 4}));
  EXPECT_EQ(cpuBlurRows(row, 5, 1, shiftTaps(0), true), (Plane{2, 1, 0, 1, 2}));
  EXPECT_EQ(cpuBlurRows(row, 5, 1, shiftTaps(4), true), (Plane{2, 3, 4, 3, 2}));
  EXPECT_EQ(cpuBlurRows(row, 5, 1, shiftTaps(1), true), (Plane{1, 0, 1, 2, 3}));
  EXPECT_EQ(cpuBlurRows(row, 5, 1, shiftTaps(3), true), (Plane{1, 2, 3, 4, 3}));
  // The same along columns (a 1x5 column).
  EXPECT_EQ(cpuBlurCols(row, 1, 5, shiftTaps(0), false), (Plane{0, 0, 0, 1, 2}));
  EXPECT_EQ(cpuBlurCols(row, 1, 5, shiftTaps(0), true), (Plane{2, 1, 0, 1, 2}));
  EXPECT_EQ(cpuBlurCols(row, 1, 5, shiftTaps(4), true), (Plane{2, 3, 4, 3, 2}));
  // Taps are applied as listed, not flipped: (1, 2, 4) on a ramp.
  const Plane r = cpuBlurRows(row, 5, 1, {0.0f, 0.0f, 1.0f, 2.0f, 4.0f}, false);
  EXPECT_EQ(r, (Plane{0 + 2 * 1 + 4 * 2, 1 + 2 * 2 + 4 * 3, 2 + 2 * 3 + 4 * 4, 3 + 2 * 4 + 4 * 4,
                      4 + 2 * 4 + 4 * 4}));
}

// (f(-2) - 8 f(-1) + 8 f(1) - f(2)) / 12 on f = x^2 along a 6-pixel row:
// interior 2x exactly; at x = 0 mirror gives 0 (f even about 0), clamp
// (0 - 0 + 8 - 4) / 12.
TEST(FlowPassesCpu, GradientBordersAreHandComputed) {
  const Plane sq{0, 1, 4, 9, 16, 25};
  Plane dx(6), dy(6);
  cpu::flow_pass::gradient(sq.data(), dx.data(), dy.data(), 6, 1, true);
  EXPECT_FLOAT_EQ(dx[0], 0.0f);
  EXPECT_FLOAT_EQ(dx[1], (1 - 8 * 0 + 8 * 4 - 9) / 12.0f);  // f(-1) = f(1) = 1
  EXPECT_FLOAT_EQ(dx[2], 4.0f);
  EXPECT_FLOAT_EQ(dx[3], 6.0f);
  EXPECT_FLOAT_EQ(dx[4], (4 - 8 * 9 + 8 * 25 - 16) / 12.0f);  // f(6) = f(4)
  EXPECT_FLOAT_EQ(dx[5], (9 - 8 * 16 + 8 * 16 - 9) / 12.0f);
  EXPECT_EQ(dy, Plane(6, 0.0f));  // one row: every tap is the pixel itself
  cpu::flow_pass::gradient(sq.data(), dx.data(), dy.data(), 6, 1, false);
  EXPECT_FLOAT_EQ(dx[0], (0 - 0 + 8 * 1 - 4) / 12.0f);
  EXPECT_FLOAT_EQ(dx[1], (0 - 0 + 8 * 4 - 9) / 12.0f);
  EXPECT_FLOAT_EQ(dx[5], (9 - 8 * 16 + 8 * 25 - 25) / 12.0f);
}

// Downsampling x + 10 y samples it at the smaller pixels' centres,
// (i + 0.5) * ws / wd - 0.5 per axis, clamped to the source.
TEST(FlowPassesCpu, DownsampleSamplesThePixelCentres) {
  for (auto [ws, hs, wd, hd] :
       {std::array{5, 3, 3, 2}, std::array{37, 23, 19, 12}, std::array{23, 37, 12, 19}}) {
    const Plane src = ramp(ws, hs);
    Plane dst(static_cast<std::size_t>(wd) * hd);
    cpu::flow_pass::downsample(src.data(), ws, hs, dst.data(), wd, hd);
    for (int y = 0; y < hd; ++y)
      for (int x = 0; x < wd; ++x)
        EXPECT_TRUE(
            nearDouble(dst[static_cast<std::size_t>(y) * wd + x], centre(x, ws, wd) + 10 * centre(y, hs, hd)))
            << ws << "x" << hs << " -> " << wd << "x" << hd << " at " << x << "," << y;
  }
}

// Prolongation of u = x_c, v = y_c (coarse pixel coordinates): the fine
// pixel's coarse centre, times the fine/coarse size ratio of its own axis.
TEST(FlowPassesCpu, UpsampleScalesEachAxisByItsOwnRatio) {
  for (auto [wc, hc, wf, hf] :
       {std::array{3, 2, 5, 3}, std::array{19, 12, 37, 23}, std::array{12, 19, 23, 37}}) {
    const std::size_t nc = static_cast<std::size_t>(wc) * hc, nf = static_cast<std::size_t>(wf) * hf;
    Plane coarse(2 * nc);
    for (int y = 0; y < hc; ++y)
      for (int x = 0; x < wc; ++x) {
        coarse[static_cast<std::size_t>(y) * wc + x] = static_cast<float>(x);
        coarse[nc + static_cast<std::size_t>(y) * wc + x] = static_cast<float>(y);
      }
    Plane fine(2 * nf);
    cpu::flow_pass::upsample(coarse.data(), wc, hc, fine.data(), wf, hf);
    const double gx = static_cast<double>(wf) / wc, gy = static_cast<double>(hf) / hc;
    for (int y = 0; y < hf; ++y)
      for (int x = 0; x < wf; ++x) {
        const std::size_t i = static_cast<std::size_t>(y) * wf + x;
        EXPECT_TRUE(nearDouble(fine[i], centre(x, wc, wf) * gx))
            << wc << "x" << hc << " u at " << x << "," << y;
        EXPECT_TRUE(nearDouble(fine[nf + i], centre(y, hc, hf) * gy))
            << wc << "x" << hc << " v at " << x << "," << y;
      }
  }
}

// Every GPU pass of the pyramid and the prolongation against the cpu pass,
// per level, every pixel, on frames whose sides are odd and unequal (so a
// ratio taken from the wrong axis, or from size - 1, changes the result).
TEST(FlowPassesGpu, PyramidAndProlongationMatchCpuPerLevel) {
  namespace tol = eval::tolerance;
  const auto kinds = gpuBackends();
  if (kinds.empty()) GTEST_SKIP() << "no GPU backend driver present (lavapipe/PoCL absent)";
  struct Frame {
    int w, h;
    float eta;
  };
  for (BackendKind kind : kinds) {
    std::string why;
    auto be = makeBackend(kind, &why);
    ASSERT_TRUE(be) << why;
    double worst = 0.0;
    for (const Frame fr : {Frame{37, 23, 0.5f}, Frame{75, 53, 0.6f}, Frame{23, 41, 0.7f}}) {
      FlowParams params;
      params.eta = fr.eta;
      params.minLevelSize = 4;
      const std::vector<FlowLevel> levels = flowPyramid(params, fr.w, fr.h);
      ASSERT_GE(levels.size(), 3u) << fr.w << "x" << fr.h;
      const std::vector<float> aa = flowGaussianTaps(flowAntiAliasSigma(fr.eta));
      const int r = static_cast<int>(aa.size() / 2);
      for (std::size_t k = 0; k < levels.size(); ++k) {
        const int w = levels[k].width, h = levels[k].height;
        const std::size_t n = static_cast<std::size_t>(w) * h;
        const std::string at = std::string(toString(kind)) + " " + std::to_string(fr.w) + "x" +
                               std::to_string(fr.h) + " level " + std::to_string(k) + " (" +
                               std::to_string(w) + "x" + std::to_string(h) + ")";
        const Plane img = noise(n, 7u + static_cast<unsigned>(k));
        auto check = [&](const char* pass, const Plane& ref, const Plane& got) {
          const double d = relativeDiff(ref, got);
          worst = std::max(worst, d);
          EXPECT_LE(d, tol::kFlowPassRelative) << at << " " << pass;
        };
        for (bool mirror : {false, true}) {
          const std::vector<ScalarArg> s{i32(w), i32(h), i32(r), i32(mirror ? 1 : 0)};
          check(mirror ? "blur_rows mirror" : "blur_rows clamp", cpuBlurRows(img, w, h, aa, mirror),
                runGpu(*be, "blur_rows", {img, aa}, n, s, w, h));
          check(mirror ? "blur_cols mirror" : "blur_cols clamp", cpuBlurCols(img, w, h, aa, mirror),
                runGpu(*be, "blur_cols", {img, aa}, n, s, w, h));
          Plane dx(n), dy(n);
          cpu::flow_pass::gradient(img.data(), dx.data(), dy.data(), w, h, mirror);
          Plane grad(dx);
          grad.insert(grad.end(), dy.begin(), dy.end());
          check(mirror ? "gradient mirror" : "gradient clamp", grad,
                runGpu(*be, "gradient", {img}, 2 * n, {i32(w), i32(h), i32(mirror ? 1 : 0)}, w, h));
        }
        if (k + 1 < levels.size()) {
          // Level k -> k + 1 (downsample) and k + 1 -> k (upsample).
          const int wd = levels[k + 1].width, hd = levels[k + 1].height;
          const std::size_t nd = static_cast<std::size_t>(wd) * hd;
          Plane down(nd);
          cpu::flow_pass::downsample(img.data(), w, h, down.data(), wd, hd);
          check("downsample", down,
                runGpu(*be, "downsample", {img}, nd, {i32(w), i32(h), i32(wd), i32(hd)}, wd, hd));
          const Plane coarse = noise(2 * nd, 99u + static_cast<unsigned>(k));
          Plane fine(2 * n);
          cpu::flow_pass::upsample(coarse.data(), wd, hd, fine.data(), w, h);
          check("upsample", fine,
                runGpu(*be, "upsample", {coarse}, 2 * n, {i32(wd), i32(hd), i32(w), i32(h)}, w, h));
        }
      }
    }
    std::printf("    %s: worst per-pass difference to cpu %.2e (relative)\n", toString(kind), worst);
  }
}
