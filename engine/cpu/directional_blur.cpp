#include "cpu/directional_blur.hpp"

#include <algorithm>
#include <vector>

#include "core/blur_math.hpp"
#include "cpu/cpu_backend.hpp"
#include "cpu/simd.hpp"

namespace strand::cpu {
namespace {

// Planar copy of the field with an r-pixel border of nearest in-image
// pixels, so the window loops need no bounds checks.
struct PaddedField {
  int stride = 0;
  std::vector<float> x, y;
};

PaddedField pad(const float* src, int w, int h, int r) {
  PaddedField p;
  p.stride = w + 2 * r;
  const std::size_t n = static_cast<std::size_t>(p.stride) * (h + 2 * r);
  p.x.resize(n);
  p.y.resize(n);
  for (int py = 0; py < h + 2 * r; ++py) {
    const int sy = std::clamp(py - r, 0, h - 1);
    for (int px = 0; px < p.stride; ++px) {
      const int sx = std::clamp(px - r, 0, w - 1);
      const std::size_t s = (static_cast<std::size_t>(sy) * w + sx) * 2;
      const std::size_t d = static_cast<std::size_t>(py) * p.stride + px;
      p.x[d] = src[s];
      p.y[d] = src[s + 1];
    }
  }
  return p;
}

// One window tap for a whole row of pixels (the loop over x vectorises).
STRAND_CPU_HOT void signTapRow(int w, float g, const float* __restrict nx, const float* __restrict ny,
                               float* __restrict vx, float* __restrict vy) {
  for (int x = 0; x < w; ++x) signAccumulate(vx[x], vy[x], nx[x], ny[x], g);
}

STRAND_CPU_HOT void tensorTapRow(int w, float g, const float* __restrict nx, const float* __restrict ny,
                                 float* __restrict vx, float* __restrict vy) {
  for (int x = 0; x < w; ++x) {
    vx[x] += g * nx[x];
    vy[x] += g * ny[x];
  }
}

}  // namespace

void directionalBlur(const float* src, float* dst, int w, int h, const BlurParams& params) {
  const int r = BlurParams::radiusFor(params.sigma);
  const int n = 2 * r + 1;
  const std::vector<float> win = makeBlurWindow(params.sigma);
  PaddedField f = pad(src, w, h, r);
  if (params.mode == BlurMode::Tensor) {
    // The double-angle vector of each pixel is the same for every window it
    // falls in: compute it once.
    for (std::size_t i = 0; i < f.x.size(); ++i) {
      float zx = 0.0f, zy = 0.0f;
      tensorAccumulate(zx, zy, f.x[i], f.y[i], 1.0f);
      f.x[i] = zx;
      f.y[i] = zy;
    }
  }
  const float g00 = win[static_cast<std::size_t>(r) * n + r];
  parallelFor(h, [&](int y0, int y1) {
    // One row at a time, every pixel of the row advanced through the window
    // together: each pixel still visits its neighbours in Algorithm 1's
    // order (centre, then raster), and the loop over x vectorises.
    std::vector<float> vx(static_cast<std::size_t>(w)), vy(static_cast<std::size_t>(w));
    for (int y = y0; y < y1; ++y) {
      const std::size_t centre = static_cast<std::size_t>(y + r) * f.stride + r;
      if (params.mode == BlurMode::Sign) {
        for (int x = 0; x < w; ++x) {
          vx[x] = g00 * f.x[centre + x];
          vy[x] = g00 * f.y[centre + x];
        }
      } else {
        std::fill(vx.begin(), vx.end(), 0.0f);
        std::fill(vy.begin(), vy.end(), 0.0f);
      }
      for (int s = -r; s <= r; ++s) {
        for (int l = -r; l <= r; ++l) {
          const float g = win[static_cast<std::size_t>(s + r) * n + (l + r)];
          const std::size_t off = static_cast<std::size_t>(y + r + s) * f.stride + (r + l);
          const float* nx = f.x.data() + off;
          const float* ny = f.y.data() + off;
          if (params.mode == BlurMode::Sign) {
            if (l == 0 && s == 0) continue;
            signTapRow(w, g, nx, ny, vx.data(), vy.data());
          } else {
            tensorTapRow(w, g, nx, ny, vx.data(), vy.data());
          }
        }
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
