#include "cpu/frangi.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include "core/frangi_math.hpp"
#include "cpu/cpu_backend.hpp"

namespace strand::cpu {
namespace {

// scipy/OpenCV "reflect": dcba|abcd|dcba. Kernels never exceed the image
// (validated), so one reflection suffices.
inline int reflect(int i, int n) {
  if (i < 0) return -i - 1;
  if (i >= n) return 2 * n - 1 - i;
  return i;
}

// Row pass: r_k(x) = sum_j f(x - j) g_k(j) for the three kernels.
void rowPass(const float* src, int w, int h, const GaussianDerivativeKernels& k, float* r0, float* r1,
             float* r2) {
  const int r = k.radius;
  parallelFor(h, [&](int y0, int y1) {
    std::vector<float> pad(static_cast<std::size_t>(w + 2 * r));
    for (int y = y0; y < y1; ++y) {
      const float* row = src + static_cast<std::size_t>(y) * w;
      for (int i = 0; i < w + 2 * r; ++i) pad[i] = row[reflect(i - r, w)];
      float* o0 = r0 + static_cast<std::size_t>(y) * w;
      float* o1 = r1 + static_cast<std::size_t>(y) * w;
      float* o2 = r2 + static_cast<std::size_t>(y) * w;
      std::fill(o0, o0 + w, 0.0f);
      std::fill(o1, o1 + w, 0.0f);
      std::fill(o2, o2 + w, 0.0f);
      for (int j = -r; j <= r; ++j) {
        const float a = k.g0()[j + r], b = k.g1()[j + r], c = k.g2()[j + r];
        const float* p = pad.data() + r - j;  // p[x] = f(x - j)
        for (int x = 0; x < w; ++x) {
          o0[x] += p[x] * a;
          o1[x] += p[x] * b;
          o2[x] += p[x] * c;
        }
      }
    }
  });
}

// Column pass for rows y0..y1: Hxx = g0(y) * r2, Hxy = g1(y) * r1,
// Hyy = g2(y) * r0, each times sigma^2.
void columnRow(int y, int w, int h, const GaussianDerivativeKernels& k, const float* r0, const float* r1,
               const float* r2, float sigma2, float* hxx, float* hxy, float* hyy) {
  const int r = k.radius;
  std::fill(hxx, hxx + w, 0.0f);
  std::fill(hxy, hxy + w, 0.0f);
  std::fill(hyy, hyy + w, 0.0f);
  for (int j = -r; j <= r; ++j) {
    const std::size_t off = static_cast<std::size_t>(reflect(y - j, h)) * w;
    const float a = k.g0()[j + r], b = k.g1()[j + r], c = k.g2()[j + r];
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

void respondRow(int y, int w, const float* hxx, const float* hxy, const float* hyy, float beta, float c,
                float sign, int scaleIndex, const FrangiOutputs& out) {
  const std::size_t base = static_cast<std::size_t>(y) * w;
  for (int x = 0; x < w; ++x) {
    const RidgePixel p = frangiPixel(hxx[x], hxy[x], hyy[x], beta, c, sign);
    const std::size_t i = base + x;
    if (scaleIndex == 0 || p.v > out.vesselness[i]) {
      out.vesselness[i] = p.v;
      out.direction[2 * i] = p.dirX * p.v;
      out.direction[2 * i + 1] = p.dirY * p.v;
      out.scale[i] = static_cast<float>(scaleIndex);
    }
  }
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
    rowPass(src, w, h, k, r0, r1, r2);
    if (!params.cAuto) {
      // Fused: the Hessian of a row goes straight into the response.
      parallelFor(h, [&](int y0, int y1) {
        std::vector<float> a(w), b(w), c(w);
        for (int y = y0; y < y1; ++y) {
          columnRow(y, w, h, k, r0, r1, r2, sigma2, a.data(), b.data(), c.data());
          respondRow(y, w, a.data(), b.data(), c.data(), params.beta, params.c, sign, scaleIndex, out);
        }
      });
      continue;
    }
    // c = auto needs max S over the image before any response.
    std::vector<float> rowMax(static_cast<std::size_t>(h), 0.0f);
    parallelFor(h, [&](int y0, int y1) {
      for (int y = y0; y < y1; ++y) {
        const std::size_t off = static_cast<std::size_t>(y) * w;
        columnRow(y, w, h, k, r0, r1, r2, sigma2, hxx + off, hxy + off, hyy + off);
        float m = 0.0f;
        for (int x = 0; x < w; ++x) {
          // S = sqrt(l1^2 + l2^2) is the Frobenius norm of the Hessian.
          const float a = hxx[off + x], b = hxy[off + x], c = hyy[off + x];
          m = std::max(m, std::sqrt(a * a + 2.0f * b * b + c * c));
        }
        rowMax[static_cast<std::size_t>(y)] = m;
      }
    });
    const float maxS = *std::max_element(rowMax.begin(), rowMax.end());
    const float c = maxS > 0.0f ? 0.5f * maxS : 1.0f;
    parallelFor(h, [&](int y0, int y1) {
      for (int y = y0; y < y1; ++y) {
        const std::size_t off = static_cast<std::size_t>(y) * w;
        respondRow(y, w, hxx + off, hxy + off, hyy + off, params.beta, c, sign, scaleIndex, out);
      }
    });
  }
}

}  // namespace strand::cpu
