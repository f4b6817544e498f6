#include "cpu/directional_blur.hpp"

#include <algorithm>
#include <cstring>
#include <vector>

#include "core/blur_math.hpp"
#include "cpu/cpu_backend.hpp"
#include "cpu/simd.hpp"

namespace strand::cpu {
namespace {

// Planar copy of the field with an r-pixel border of nearest in-image
// pixels, so the window loops need no bounds checks. Lives in the caller's
// scratch: a fresh 2 x 8.5 MB per 1080p frame cost page faults and zeroing.
struct PaddedField {
  int stride = 0;
  std::size_t size = 0;
  float* x = nullptr;
  float* y = nullptr;
};

PaddedField pad(const float* src, int w, int h, int r, float* scratch) {
  PaddedField p;
  p.stride = w + 2 * r;
  p.size = static_cast<std::size_t>(p.stride) * (h + 2 * r);
  p.x = scratch;
  p.y = scratch + p.size;
  parallelFor(h + 2 * r, [&](int y0, int y1) {
    for (int py = y0; py < y1; ++py) {
      const int sy = std::clamp(py - r, 0, h - 1);
      for (int px = 0; px < p.stride; ++px) {
        const int sx = std::clamp(px - r, 0, w - 1);
        const std::size_t s = (static_cast<std::size_t>(sy) * w + sx) * 2;
        const std::size_t d = static_cast<std::size_t>(py) * p.stride + px;
        p.x[d] = src[s];
        p.y[d] = src[s + 1];
      }
    }
  });
  return p;
}

// One output row, K * 8 pixels at a time: their running sums stay in GCC
// vector registers (8 floats each) across the whole window, and every pixel
// still visits its neighbours in Algorithm 1's order (centre, then raster),
// with signAccumulate's / tensorAccumulate's operations in the same order.
// Each tap depends on the previous one (the sign test reads the running
// sum), so K independent vectors hide that latency; K = 1 takes the
// remainder. The load/store lambdas pass vectors by value, which -Wpsabi
// flags in the baseline clone; they are local and inlined, so no ABI
// boundary is crossed.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wpsabi"
using V = float __attribute__((vector_size(32)));
constexpr int kLanes = 8;

template <bool Sign, int K>
[[gnu::always_inline]] inline void blurBlock(const float* fx, const float* fy, int stride, int r,
                                             const float* win, int x0, float* vx, float* vy) {
  auto load = [](const float* p) {
    V v;
    std::memcpy(&v, p, sizeof v);
    return v;
  };
  const int n = 2 * r + 1;
  const std::size_t centre = static_cast<std::size_t>(r) * stride + r + x0;
  const float g00 = win[static_cast<std::size_t>(r) * n + r];
  V ax[K], ay[K];
#pragma GCC unroll 16
  for (int k = 0; k < K; ++k) {
    ax[k] = Sign ? g00 * load(fx + centre + k * kLanes) : V{};
    ay[k] = Sign ? g00 * load(fy + centre + k * kLanes) : V{};
  }
  for (int s = 0; s < n; ++s) {
    for (int l = 0; l < n; ++l) {
      if (Sign && s == r && l == r) continue;
      const float g = win[static_cast<std::size_t>(s) * n + l];
      const V gv = V{} + g;
      const float* px = fx + static_cast<std::size_t>(s) * stride + l + x0;
      const float* py = fy + static_cast<std::size_t>(s) * stride + l + x0;
#pragma GCC unroll 16
      for (int k = 0; k < K; ++k) {
        const V nx = load(px + k * kLanes), ny = load(py + k * kLanes);
        if constexpr (Sign) {
          const V d = ax[k] * nx + ay[k] * ny;
          const V sg = d > 0.0f ? gv : -gv;
          ax[k] += sg * nx;
          ay[k] += sg * ny;
        } else {
          ax[k] += gv * nx;
          ay[k] += gv * ny;
        }
      }
    }
  }
#pragma GCC unroll 16
  for (int k = 0; k < K; ++k) {
    std::memcpy(vx + x0 + k * kLanes, &ax[k], sizeof(V));
    std::memcpy(vy + x0 + k * kLanes, &ay[k], sizeof(V));
  }
}

template <bool Sign>
STRAND_CPU_HOT void blurRow(const float* fx, const float* fy, int stride, int w, int r, const float* win,
                            float* vx, float* vy) {
  constexpr int K = 8;
  int x0 = 0;
  for (; x0 + K * kLanes <= w; x0 += K * kLanes) blurBlock<Sign, K>(fx, fy, stride, r, win, x0, vx, vy);
  for (; x0 + kLanes <= w; x0 += kLanes) blurBlock<Sign, 1>(fx, fy, stride, r, win, x0, vx, vy);
  const int n = 2 * r + 1;
  const std::size_t centre = static_cast<std::size_t>(r) * stride + r;
  const float g00 = win[static_cast<std::size_t>(r) * n + r];
  for (; x0 < w; ++x0) {  // the same sums, one pixel at a time
    float ax = Sign ? g00 * fx[centre + x0] : 0.0f, ay = Sign ? g00 * fy[centre + x0] : 0.0f;
    for (int s = 0; s < n; ++s) {
      for (int l = 0; l < n; ++l) {
        if (Sign && s == r && l == r) continue;
        const float g = win[static_cast<std::size_t>(s) * n + l];
        const std::size_t off = static_cast<std::size_t>(s) * stride + l + x0;
        if constexpr (Sign) {
          signAccumulate(ax, ay, fx[off], fy[off], g);
        } else {
          ax += g * fx[off];
          ay += g * fy[off];
        }
      }
    }
    vx[x0] = ax;
    vy[x0] = ay;
  }
}
#pragma GCC diagnostic pop

}  // namespace

std::size_t directionalBlurScratchFloats(int w, int h, const BlurParams& params) {
  const int r = BlurParams::radiusFor(params.sigma);
  return 2 * static_cast<std::size_t>(w + 2 * r) * static_cast<std::size_t>(h + 2 * r);
}

void directionalBlur(const float* src, float* dst, int w, int h, const BlurParams& params) {
  std::vector<float> scratch(directionalBlurScratchFloats(w, h, params));
  directionalBlur(src, dst, w, h, params, scratch.data());
}

void directionalBlur(const float* src, float* dst, int w, int h, const BlurParams& params, float* scratch) {
  const int r = BlurParams::radiusFor(params.sigma);
  const std::vector<float> win = makeBlurWindow(params.sigma);
  PaddedField f = pad(src, w, h, r, scratch);
  if (params.mode == BlurMode::Tensor) {
    // The double-angle vector of each pixel is the same for every window it
    // falls in: compute it once.
    for (std::size_t i = 0; i < f.size; ++i) {
      float zx = 0.0f, zy = 0.0f;
      tensorAccumulate(zx, zy, f.x[i], f.y[i], 1.0f);
      f.x[i] = zx;
      f.y[i] = zy;
    }
  }
  parallelFor(h, [&](int y0, int y1) {
    std::vector<float> vx(static_cast<std::size_t>(w)), vy(static_cast<std::size_t>(w));
    for (int y = y0; y < y1; ++y) {
      // Window origin (top-left neighbour) of the row's first pixel.
      const std::size_t origin = static_cast<std::size_t>(y) * f.stride;
      if (params.mode == BlurMode::Sign) {
        blurRow<true>(f.x + origin, f.y + origin, f.stride, w, r, win.data(), vx.data(), vy.data());
      } else {
        blurRow<false>(f.x + origin, f.y + origin, f.stride, w, r, win.data(), vx.data(), vy.data());
      }
      float* out = dst + static_cast<std::size_t>(y) * w * 2;
      for (int x = 0; x < w; ++x) {
        if (params.mode == BlurMode::Sign) {
          out[2 * x] = vx[x];
          out[2 * x + 1] = vy[x];
        } else {
          tensorResolve(vx[x], vy[x], out[2 * x], out[2 * x + 1]);
        }
      }
    }
  });
}

}  // namespace strand::cpu
