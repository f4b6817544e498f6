#include "cpu/frangi.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <vector>

#include "core/frangi_math.hpp"
#include "cpu/cpu_backend.hpp"
#include "cpu/simd.hpp"

namespace strand::cpu {
namespace {

// scipy/OpenCV "reflect": dcba|abcd|dcba. Kernels never exceed the image
// (validated), so one reflection suffices.
inline int reflect(int i, int n) {
  if (i < 0) return -i - 1;
  if (i >= n) return 2 * n - 1 - i;
  return i;
}

// The non-negative half of one scale's taps, k = 0..r. makeGaussianDerivativeKernels
// builds g0 and g2 exactly even and g1 exactly odd, so each pass adds the
// pixels at +-k first and multiplies once: r + 1 products per output
// instead of 2r + 1. The GPU programs pair the taps in the same order, so
// the backends still agree to rounding.
struct HalfTaps {
  int r = 0;
  std::vector<float> g0, g1, g2;
  float sigma2 = 1.0f;
};

HalfTaps halfTaps(float sigma) {
  const GaussianDerivativeKernels k = makeGaussianDerivativeKernels(sigma);
  HalfTaps t;
  t.r = k.radius;
  t.sigma2 = sigma * sigma;
  for (int i = 0; i <= t.r; ++i) {
    t.g0.push_back(k.g0()[t.r + i]);
    t.g1.push_back(k.g1()[t.r + i]);
    t.g2.push_back(k.g2()[t.r + i]);
  }
  return t;
}

// Row pass of one row: r_k(x) = sum_j f(x - j) g_k(j), with pad the row and
// r reflected pixels on each side. Even g0, g2 take f(x-j) + f(x+j), odd g1
// takes f(x-j) - f(x+j) (g1(-j) = -g1(j)).
STRAND_CPU_HOT void rowLine(const float* __restrict pad, int w, int r, const float* g0, const float* g1,
                            const float* g2, float* __restrict o0, float* __restrict o1,
                            float* __restrict o2) {
  const float* c = pad + r;
  const float a0 = g0[0], b0 = g2[0];
  for (int x = 0; x < w; ++x) {
    o0[x] = c[x] * a0;
    o1[x] = 0.0f;
    o2[x] = c[x] * b0;
  }
  for (int j = 1; j <= r; ++j) {
    const float a = g0[j], b = g1[j], e = g2[j];
    const float* m = c - j;  // f(x - j)
    const float* p = c + j;  // f(x + j)
    for (int x = 0; x < w; ++x) {
      const float s = m[x] + p[x], d = m[x] - p[x];
      o0[x] += s * a;
      o1[x] += d * b;
      o2[x] += s * e;
    }
  }
}

// Column pass of one row from the 2r+1 row-pass rows around it (rows[j + r]
// is row y + j): Hxx = g0(y) * r2, Hxy = g1(y) * r1, Hyy = g2(y) * r0, each
// times sigma^2 at the end (as the GPU twins do). 16 pixels at a time in
// GCC vector registers (8 floats each, two SSE halves in the baseline
// clone) that stay in registers across the taps; GCC's own vectoriser
// leaves this loop nest scalar.
// The load/store lambdas pass vectors by value, which -Wpsabi flags in the
// baseline clone; they are local and inlined, so no ABI boundary is crossed.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wpsabi"
STRAND_CPU_HOT void columnLine(const float* const* r0, const float* const* r1, const float* const* r2, int w,
                               int r, const float* g0, const float* g1, const float* g2, float sigma2,
                               float* hxx, float* hxy, float* hyy) {
  using V = float __attribute__((vector_size(32)));
  constexpr int L = 8;
  auto load = [](const float* p) {
    V v;
    std::memcpy(&v, p, sizeof v);
    return v;
  };
  auto store = [](float* p, V v) { std::memcpy(p, &v, sizeof v); };
  int x0 = 0;
  for (; x0 + 2 * L <= w; x0 += 2 * L) {
    V ax0 = load(r2[r] + x0) * g0[0], ax1 = load(r2[r] + x0 + L) * g0[0];
    V ay0 = V{}, ay1 = V{};
    V az0 = load(r0[r] + x0) * g2[0], az1 = load(r0[r] + x0 + L) * g2[0];
    for (int j = 1; j <= r; ++j) {
      // The row pass's pairing along y: row y - j is f(y - j).
      const float *m0 = r0[r - j] + x0, *p0 = r0[r + j] + x0;
      const float *m1 = r1[r - j] + x0, *p1 = r1[r + j] + x0;
      const float *m2 = r2[r - j] + x0, *p2 = r2[r + j] + x0;
      const float a = g0[j], b = g1[j], e = g2[j];
      ax0 += (load(m2) + load(p2)) * a;
      ax1 += (load(m2 + L) + load(p2 + L)) * a;
      ay0 += (load(m1) - load(p1)) * b;
      ay1 += (load(m1 + L) - load(p1 + L)) * b;
      az0 += (load(m0) + load(p0)) * e;
      az1 += (load(m0 + L) + load(p0 + L)) * e;
    }
    store(hxx + x0, ax0 * sigma2);
    store(hxx + x0 + L, ax1 * sigma2);
    store(hxy + x0, ay0 * sigma2);
    store(hxy + x0 + L, ay1 * sigma2);
    store(hyy + x0, az0 * sigma2);
    store(hyy + x0 + L, az1 * sigma2);
  }
  for (; x0 < w; ++x0) {  // the same sums, one pixel at a time
    float ax = r2[r][x0] * g0[0], ay = 0.0f, az = r0[r][x0] * g2[0];
    for (int j = 1; j <= r; ++j) {
      ax += (r2[r - j][x0] + r2[r + j][x0]) * g0[j];
      ay += (r1[r - j][x0] - r1[r + j][x0]) * g1[j];
      az += (r0[r - j][x0] + r0[r + j][x0]) * g2[j];
    }
    hxx[x0] = ax * sigma2;
    hxy[x0] = ay * sigma2;
    hyy[x0] = az * sigma2;
  }
}

#pragma GCC diagnostic pop

// Response of one row: V and V' = v1 V into row buffers. The per-pixel math
// is branch-free and sits alone in this loop so that it vectorises.
STRAND_CPU_HOT void responseLine(int w, const float* __restrict hxx, const float* __restrict hxy,
                                 const float* __restrict hyy, float beta, float c, float sign,
                                 float* __restrict v, float* __restrict dx, float* __restrict dy) {
  for (int x = 0; x < w; ++x) {
    const RidgePixel p = frangiPixel(hxx[x], hxy[x], hyy[x], beta, c, sign);
    v[x] = p.v;
    dx[x] = p.dirX * p.v;
    dy[x] = p.dirY * p.v;
  }
}

// Keeps, per pixel, the scale with the largest V (the first scale always).
STRAND_CPU_HOT void mergeLine(int w, bool first, float scaleIndex, const float* __restrict v,
                              const float* __restrict dx, const float* __restrict dy,
                              float* __restrict vessel, float* __restrict dir, float* __restrict scale) {
  if (first) {
    for (int x = 0; x < w; ++x) {
      vessel[x] = v[x];
      dir[2 * x] = dx[x];
      dir[2 * x + 1] = dy[x];
      scale[x] = scaleIndex;
    }
    return;
  }
  // Bitwise blends, not ?: - GCC turns "store what was loaded" into a
  // conditional store, which it does not vectorise. may_alias: the same
  // floats are read as floats for the comparison.
  using Bits = std::uint32_t __attribute__((may_alias));
  const std::uint32_t si = std::bit_cast<std::uint32_t>(scaleIndex);
  auto* bv = reinterpret_cast<Bits*>(vessel);
  auto* bd = reinterpret_cast<Bits*>(dir);
  auto* bs = reinterpret_cast<Bits*>(scale);
  for (int x = 0; x < w; ++x) {
    const std::uint32_t m = 0u - static_cast<std::uint32_t>(v[x] > vessel[x]);
    bv[x] = (std::bit_cast<std::uint32_t>(v[x]) & m) | (bv[x] & ~m);
    bd[2 * x] = (std::bit_cast<std::uint32_t>(dx[x]) & m) | (bd[2 * x] & ~m);
    bd[2 * x + 1] = (std::bit_cast<std::uint32_t>(dy[x]) & m) | (bd[2 * x + 1] & ~m);
    bs[x] = (si & m) | (bs[x] & ~m);
  }
}

// max over the row of S = |H|_F = sqrt(l1^2 + l2^2).
STRAND_CPU_HOT float rowMaxS(int w, const float* __restrict hxx, const float* __restrict hxy,
                             const float* __restrict hyy) {
  float m = 0.0f;
  for (int x = 0; x < w; ++x) {
    const float a = hxx[x], b = hxy[x], c = hyy[x];
    m = std::max(m, a * a + 2.0f * b * b + c * c);  // max of S^2, one sqrt at the end
  }
  return std::sqrt(m);
}

// Hessian rows of one band [y0, y1) of one scale, in one sweep: the row
// pass of each image row goes into a ring of the last 2r+1 rows (3 planes,
// 3 (2r+1) w floats: 200 KB at 640 wide and sigma 2, ~780 KB at 1920 wide
// and sigma 4, within a 1 MB L2), and each output row is summed from the
// ring and handed to sink(y, hxx, hxy, hyy) while it is still in L1. Only
// the band's 2r halo rows are row-filtered twice.
template <class Sink>
void hessianBand(const float* src, int w, int h, const HalfTaps& t, int y0, int y1, const Sink& sink) {
  const int r = t.r, n = 2 * r + 1;
  const std::size_t sw = static_cast<std::size_t>(w);
  std::vector<float> ring(3 * static_cast<std::size_t>(n) * sw);
  std::vector<float> pad(sw + 2 * static_cast<std::size_t>(r));
  std::vector<float> hrow(3 * sw);
  std::vector<const float*> rows(3 * static_cast<std::size_t>(n));
  auto slot = [&](int plane, int v) {  // ring row of virtual row v (may be < 0 or >= h)
    const int s = ((v % n) + n) % n;
    return ring.data() + (static_cast<std::size_t>(plane) * n + static_cast<std::size_t>(s)) * sw;
  };
  auto filterRow = [&](int v) {  // row pass of image row reflect(v) into v's slot
    const float* row = src + static_cast<std::size_t>(reflect(v, h)) * sw;
    for (int i = 0; i < r; ++i) {
      pad[static_cast<std::size_t>(i)] = row[reflect(i - r, w)];
      pad[sw + static_cast<std::size_t>(r + i)] = row[reflect(w + i, w)];
    }
    std::copy(row, row + w, pad.begin() + r);
    rowLine(pad.data(), w, r, t.g0.data(), t.g1.data(), t.g2.data(), slot(0, v), slot(1, v), slot(2, v));
  };
  for (int v = y0 - r; v < y0 + r; ++v) filterRow(v);
  float* hxx = hrow.data();
  float* hxy = hxx + sw;
  float* hyy = hxy + sw;
  for (int y = y0; y < y1; ++y) {
    filterRow(y + r);
    for (int j = -r; j <= r; ++j) {
      const std::size_t k = static_cast<std::size_t>(j + r);
      rows[k] = slot(0, y + j);
      rows[n + k] = slot(1, y + j);
      rows[2 * n + k] = slot(2, y + j);
    }
    columnLine(rows.data(), rows.data() + n, rows.data() + 2 * n, w, r, t.g0.data(), t.g1.data(), t.g2.data(),
               t.sigma2, hxx, hxy, hyy);
    sink(y, hxx, hxy, hyy);
  }
}

}  // namespace

void frangi(const float* src, int w, int h, const FrangiParams& params, float* scratch,
            const FrangiOutputs& out) {
  const std::size_t n = static_cast<std::size_t>(w) * h;
  const float sign = params.polarity == Polarity::Bright ? 1.0f : -1.0f;
  for (std::size_t si = 0; si < params.sigmas.size(); ++si) {
    const HalfTaps t = halfTaps(params.sigmas[si]);
    const bool first = si == 0;
    const float scaleIndex = static_cast<float>(si);
    auto respond = [&](int y, const float* a, const float* b, const float* c, float cc) {
      const std::size_t off = static_cast<std::size_t>(y) * w;
      thread_local std::vector<float> tmp;  // one row of V, V'x, V'y per pool thread, kept across calls
      tmp.resize(3 * static_cast<std::size_t>(w));
      float* v = tmp.data();
      responseLine(w, a, b, c, params.beta, cc, sign, v, v + w, v + 2 * w);
      mergeLine(w, first, scaleIndex, v, v + w, v + 2 * w, out.vesselness + off, out.direction + 2 * off,
                out.scale + off);
    };
    if (!params.cAuto) {
      // Fused: the Hessian of a row goes straight into the response.
      parallelFor(h, [&](int y0, int y1) {
        hessianBand(src, w, h, t, y0, y1, [&](int y, const float* a, const float* b, const float* c) {
          respond(y, a, b, c, params.c);
        });
      });
      continue;
    }
    // c = auto needs max S over the image before any response: the Hessian
    // is kept whole (scratch) for a second sweep.
    float* hxx = scratch;
    float* hxy = scratch + n;
    float* hyy = scratch + 2 * n;
    std::vector<float> rowMax(static_cast<std::size_t>(h), 0.0f);
    parallelFor(h, [&](int y0, int y1) {
      hessianBand(src, w, h, t, y0, y1, [&](int y, const float* a, const float* b, const float* c) {
        const std::size_t off = static_cast<std::size_t>(y) * w;
        std::copy(a, a + w, hxx + off);
        std::copy(b, b + w, hxy + off);
        std::copy(c, c + w, hyy + off);
        rowMax[static_cast<std::size_t>(y)] = rowMaxS(w, a, b, c);
      });
    });
    const float maxS = *std::max_element(rowMax.begin(), rowMax.end());
    const float c = maxS > 0.0f ? 0.5f * maxS : 1.0f;
    parallelFor(h, [&](int y0, int y1) {
      for (int y = y0; y < y1; ++y) {
        const std::size_t off = static_cast<std::size_t>(y) * w;
        respond(y, hxx + off, hxy + off, hyy + off, c);
      }
    });
  }
}

}  // namespace strand::cpu
