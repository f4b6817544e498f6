#include "cpu/frangi.hpp"

#include <algorithm>
#include <cmath>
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

// One row of the row pass: r_k(x) = sum_j f(x - j) g_k(j); pad holds the row
// with r reflected pixels on each side.
STRAND_CPU_HOT void rowLine(const float* pad, int w, int r, const float* g0, const float* g1, const float* g2,
                            float* o0, float* o1, float* o2) {
  std::fill(o0, o0 + w, 0.0f);
  std::fill(o1, o1 + w, 0.0f);
  std::fill(o2, o2 + w, 0.0f);
  for (int j = -r; j <= r; ++j) {
    const float a = g0[j + r], b = g1[j + r], c = g2[j + r];
    const float* p = pad + r - j;  // p[x] = f(x - j)
    for (int x = 0; x < w; ++x) {
      o0[x] += p[x] * a;
      o1[x] += p[x] * b;
      o2[x] += p[x] * c;
    }
  }
}

void rowPass(const float* src, int w, int h, const GaussianDerivativeKernels& k, float* r0, float* r1,
             float* r2) {
  const int r = k.radius;
  parallelFor(h, [&](int y0, int y1) {
    std::vector<float> pad(static_cast<std::size_t>(w + 2 * r));
    for (int y = y0; y < y1; ++y) {
      const float* row = src + static_cast<std::size_t>(y) * w;
      for (int i = 0; i < w + 2 * r; ++i) pad[i] = row[reflect(i - r, w)];
      const std::size_t off = static_cast<std::size_t>(y) * w;
      rowLine(pad.data(), w, r, k.g0(), k.g1(), k.g2(), r0 + off, r1 + off, r2 + off);
    }
  });
}

// Column pass for row y: Hxx = g0(y) * r2, Hxy = g1(y) * r1, Hyy = g2(y) * r0,
// each times sigma^2.
STRAND_CPU_HOT void columnRow(int y, int w, int h, int r, const float* g0, const float* g1, const float* g2,
                              const float* r0, const float* r1, const float* r2, float sigma2, float* hxx,
                              float* hxy, float* hyy) {
  std::fill(hxx, hxx + w, 0.0f);
  std::fill(hxy, hxy + w, 0.0f);
  std::fill(hyy, hyy + w, 0.0f);
  for (int j = -r; j <= r; ++j) {
    const std::size_t off = static_cast<std::size_t>(reflect(y - j, h)) * w;
    const float a = g0[j + r], b = g1[j + r], c = g2[j + r];
    const float* p0 = r0 + off;
    const float* p1 = r1 + off;
    const float* p2 = r2 + off;
    for (int x = 0; x < w; ++x) {
      hxx[x] += p2[x] * a;
      hxy[x] += p1[x] * b;
      hyy[x] += p0[x] * c;
    }
  }
  for (int x = 0; x < w; ++x) {
    hxx[x] *= sigma2;
    hxy[x] *= sigma2;
    hyy[x] *= sigma2;
  }
}

// Response of one row: V and V' = v1 V into plain row buffers. The heavy
// per-pixel math sits alone in this loop so that it vectorises.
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
void mergeLine(int w, int scaleIndex, const float* v, const float* dx, const float* dy, float* vessel,
               float* dir, float* scale) {
  const float fs = static_cast<float>(scaleIndex);
  for (int x = 0; x < w; ++x) {
    if (scaleIndex == 0 || v[x] > vessel[x]) {
      vessel[x] = v[x];
      dir[2 * x] = dx[x];
      dir[2 * x + 1] = dy[x];
      scale[x] = fs;
    }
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

}  // namespace

void frangi(const float* src, int w, int h, const FrangiParams& params, float* scratch,
            const FrangiOutputs& out) {
  const std::size_t n = static_cast<std::size_t>(w) * h;
  float* r0 = scratch;
  float* r1 = scratch + n;
  float* r2 = scratch + 2 * n;
  float* hxx = scratch + 3 * n;
  float* hxy = scratch + 4 * n;
  float* hyy = scratch + 5 * n;
  const float sign = params.polarity == Polarity::Bright ? 1.0f : -1.0f;
  for (std::size_t si = 0; si < params.sigmas.size(); ++si) {
    const float sigma = params.sigmas[si];
    const auto k = makeGaussianDerivativeKernels(sigma);
    const float sigma2 = sigma * sigma;
    const int scaleIndex = static_cast<int>(si);
    const int r = k.radius;
    auto respond = [&](int y, const float* a, const float* b, const float* c, float cc, float* tmp) {
      const std::size_t off = static_cast<std::size_t>(y) * w;
      float* v = tmp;
      float* dx = tmp + w;
      float* dy = tmp + 2 * w;
      responseLine(w, a, b, c, params.beta, cc, sign, v, dx, dy);
      mergeLine(w, scaleIndex, v, dx, dy, out.vesselness + off, out.direction + 2 * off, out.scale + off);
    };
    rowPass(src, w, h, k, r0, r1, r2);
    if (!params.cAuto) {
      // Fused: the Hessian of a row goes straight into the response.
      parallelFor(h, [&](int y0, int y1) {
        std::vector<float> a(w), b(w), c(w), tmp(3 * static_cast<std::size_t>(w));
        for (int y = y0; y < y1; ++y) {
          columnRow(y, w, h, r, k.g0(), k.g1(), k.g2(), r0, r1, r2, sigma2, a.data(), b.data(), c.data());
          respond(y, a.data(), b.data(), c.data(), params.c, tmp.data());
        }
      });
      continue;
    }
    // c = auto needs max S over the image before any response.
    std::vector<float> rowMax(static_cast<std::size_t>(h), 0.0f);
    parallelFor(h, [&](int y0, int y1) {
      for (int y = y0; y < y1; ++y) {
        const std::size_t off = static_cast<std::size_t>(y) * w;
        columnRow(y, w, h, r, k.g0(), k.g1(), k.g2(), r0, r1, r2, sigma2, hxx + off, hxy + off, hyy + off);
        rowMax[static_cast<std::size_t>(y)] = rowMaxS(w, hxx + off, hxy + off, hyy + off);
      }
    });
    const float maxS = *std::max_element(rowMax.begin(), rowMax.end());
    const float c = maxS > 0.0f ? 0.5f * maxS : 1.0f;
    parallelFor(h, [&](int y0, int y1) {
      std::vector<float> tmp(3 * static_cast<std::size_t>(w));
      for (int y = y0; y < y1; ++y) {
        const std::size_t off = static_cast<std::size_t>(y) * w;
        respond(y, hxx + off, hxy + off, hyy + off, c, tmp.data());
      }
    });
  }
}

}  // namespace strand::cpu
