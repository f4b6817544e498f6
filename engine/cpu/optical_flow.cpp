// Brox et al. 2004 optical flow on the cpu: the reference implementation.
// Every pass here has a twin entry of the same name in
// shaders/optical_flow.comp and kernels/optical_flow.cl, with the same
// arithmetic in the same order; engine/gpu/optical_flow.cpp records the same
// sequence of passes. docs/optical-flow.md derives the equations.
#include "cpu/optical_flow.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/partitioner.h>

#include <algorithm>
#include <cmath>
#include <vector>

namespace strand::cpu {
namespace {

// Plane indices of the multi-plane work arrays (the GPU buffers use the same).
enum Term { kIz, kIx, kIy, kIxx, kIxy, kIyy, kIxz, kIyz, kTerms };
// The data part of the 2x2 system (robust()) and Psi' of the smoothness term.
enum Coef { kA11, kA22, kA12, kB1, kB2, kPsiS, kCoefs };

// The SOR system in checkerboard order. Per colour (0: x + y even) each
// field has its own array in which the colour's pixels of a row sit side by
// side, so a red-black half-sweep reads and writes contiguous memory and
// vectorises; the GPU keeps the planar layout (same values, same
// arithmetic). Pixel (x, y) is at (y + 1) * stride + 1 + x / 2; a margin of
// one element and one row holds zeros: the neighbours across the border,
// whose weights are 0.
enum Field { kWE, kWW, kWS, kWN, kCA12, kCB1, kCB2, kInvD1, kInvD2, kDU, kDV, kFields };
struct Checker {
  float* base = nullptr;
  std::size_t stride = 0, plane = 0;
  float* field(int colour, int f) const {
    return base + (static_cast<std::size_t>(colour) * kFields + static_cast<std::size_t>(f)) * plane;
  }
  std::size_t index(int x, int y) const {
    return static_cast<std::size_t>(y + 1) * stride + 1 + static_cast<std::size_t>(x / 2);
  }
};

// A band of rows [y0, y1) of the current level.
struct Rows {
  int y0, y1;
};

// Runs the passes of one level, each pass a tbb::parallel_for over blocks
// of rows that returns once every block is done (the next pass reads its
// neighbours' rows; an exception in a pass propagates from it). Levels below
// ~16k pixels run on the calling thread: a pass there takes microseconds,
// about what handing it out costs.
class RowPasses {
 public:
  RowPasses(int w, int h) : h_(h), serial_(static_cast<long>(w) * h < 16384) {}

  template <class Pass>
  void operator()(const Pass& pass) {
    if (serial_) {
      pass(Rows{0, h_});
      return;
    }
    tbb::parallel_for(
        tbb::blocked_range<int>(0, h_, 8),
        [&](const tbb::blocked_range<int>& r) {
          pass(Rows{r.begin(), r.end()});
        },
        affinity_);
  }

 private:
  int h_;
  bool serial_;
  // Every pass of a level splits the rows the same way; this replays the
  // last pass's block-to-thread mapping, so a thread keeps its rows in cache
  // from pass to pass.
  tbb::affinity_partitioner affinity_;
};

// One pass over every row, threaded when the level is large enough.
template <class Pass>
void forRows(int w, int h, const Pass& pass) {
  RowPasses(w, h)(pass);
}

inline int borderIndex(int i, int n, bool mirror) {
  if (mirror) {
    if (i < 0) i = -i;
    if (i >= n) i = 2 * (n - 1) - i;
  }
  return std::clamp(i, 0, n - 1);
}

// Bilinear sample of one plane at (x, y), already inside [0,w-1]x[0,h-1].
inline float bilinear(const float* p, int w, int h, float x, float y) {
  const int x0 = static_cast<int>(std::floor(x)), y0 = static_cast<int>(std::floor(y));
  const int x1 = std::min(x0 + 1, w - 1), y1 = std::min(y0 + 1, h - 1);
  const float fx = x - static_cast<float>(x0), fy = y - static_cast<float>(y0);
  const float* r0 = p + static_cast<std::size_t>(y0) * w;
  const float* r1 = p + static_cast<std::size_t>(y1) * w;
  const float top = (1.0f - fx) * r0[x0] + fx * r0[x1];
  const float bottom = (1.0f - fx) * r1[x0] + fx * r1[x1];
  return (1.0f - fy) * top + fy * bottom;
}

struct Border {
  bool mirror;
};

// blur_rows / blur_cols: dst = taps (2r+1) along x / y.
void blurRows(const float* src, float* dst, int w, int h, const std::vector<float>& taps, Border b) {
  const int r = static_cast<int>(taps.size() / 2);
  forRows(w, h, [&](Rows rows) {
    const int y0 = rows.y0, y1 = rows.y1;
    for (int y = y0; y < y1; ++y) {
      const float* s = src + static_cast<std::size_t>(y) * w;
      float* d = dst + static_cast<std::size_t>(y) * w;
      for (int x = 0; x < w; ++x) {
        float acc = 0.0f;
        for (int k = 0; k <= 2 * r; ++k) acc += taps[k] * s[borderIndex(x + k - r, w, b.mirror)];
        d[x] = acc;
      }
    }
  });
}

void blurCols(const float* src, float* dst, int w, int h, const std::vector<float>& taps, Border b) {
  const int r = static_cast<int>(taps.size() / 2);
  forRows(w, h, [&](Rows rows) {
    const int y0 = rows.y0, y1 = rows.y1;
    for (int y = y0; y < y1; ++y) {
      float* d = dst + static_cast<std::size_t>(y) * w;
      for (int x = 0; x < w; ++x) {
        float acc = 0.0f;
        for (int k = 0; k <= 2 * r; ++k) {
          acc += taps[k] * src[static_cast<std::size_t>(borderIndex(y + k - r, h, b.mirror)) * w + x];
        }
        d[x] = acc;
      }
    }
  });
}

// downsample: bilinear resampling of the (already blurred) level above at
// the centres of the smaller level's pixels.
void downsample(const float* src, int ws, int hs, float* dst, int wd, int hd) {
  const float sx = static_cast<float>(ws) / static_cast<float>(wd);
  const float sy = static_cast<float>(hs) / static_cast<float>(hd);
  forRows(wd, hd, [&](Rows rows) {
    const int y0 = rows.y0, y1 = rows.y1;
    for (int y = y0; y < y1; ++y) {
      const float cy =
          std::clamp((static_cast<float>(y) + 0.5f) * sy - 0.5f, 0.0f, static_cast<float>(hs - 1));
      for (int x = 0; x < wd; ++x) {
        const float cx =
            std::clamp((static_cast<float>(x) + 0.5f) * sx - 0.5f, 0.0f, static_cast<float>(ws - 1));
        dst[static_cast<std::size_t>(y) * wd + x] = bilinear(src, ws, hs, cx, cy);
      }
    }
  });
}

// gradient: 5-point central differences (f(-2) - 8 f(-1) + 8 f(1) - f(2)) / 12.
inline float stencil5(float m2, float m1, float p1, float p2) {
  return (m2 - 8.0f * m1 + 8.0f * p1 - p2) * (1.0f / 12.0f);
}

void gradient(const float* src, float* dx, float* dy, int w, int h, Border b, Rows rows) {
  const int y0 = rows.y0, y1 = rows.y1;
  for (int y = y0; y < y1; ++y) {
    const float* rm2 = src + static_cast<std::size_t>(borderIndex(y - 2, h, b.mirror)) * w;
    const float* rm1 = src + static_cast<std::size_t>(borderIndex(y - 1, h, b.mirror)) * w;
    const float* rp1 = src + static_cast<std::size_t>(borderIndex(y + 1, h, b.mirror)) * w;
    const float* rp2 = src + static_cast<std::size_t>(borderIndex(y + 2, h, b.mirror)) * w;
    const float* r = src + static_cast<std::size_t>(y) * w;
    for (int x = 0; x < w; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * w + x;
      dx[i] = stencil5(r[borderIndex(x - 2, w, b.mirror)], r[borderIndex(x - 1, w, b.mirror)],
                       r[borderIndex(x + 1, w, b.mirror)], r[borderIndex(x + 2, w, b.mirror)]);
      dy[i] = stencil5(rm2[x], rm1[x], rp1[x], rp2[x]);
    }
  }
}

// hessian: Ixx = Dx(Ix), Ixy = Dy(Ix), Iyy = Dy(Iy) with the same stencil.
void hessian(const float* ix, const float* iy, float* ixx, float* ixy, float* iyy, int w, int h, Border b,
             Rows rows) {
  const int y0 = rows.y0, y1 = rows.y1;
  for (int y = y0; y < y1; ++y) {
    const std::size_t om2 = static_cast<std::size_t>(borderIndex(y - 2, h, b.mirror)) * w;
    const std::size_t om1 = static_cast<std::size_t>(borderIndex(y - 1, h, b.mirror)) * w;
    const std::size_t op1 = static_cast<std::size_t>(borderIndex(y + 1, h, b.mirror)) * w;
    const std::size_t op2 = static_cast<std::size_t>(borderIndex(y + 2, h, b.mirror)) * w;
    const std::size_t o = static_cast<std::size_t>(y) * w;
    for (int x = 0; x < w; ++x) {
      const std::size_t i = o + x;
      ixx[i] = stencil5(ix[o + borderIndex(x - 2, w, b.mirror)], ix[o + borderIndex(x - 1, w, b.mirror)],
                        ix[o + borderIndex(x + 1, w, b.mirror)], ix[o + borderIndex(x + 2, w, b.mirror)]);
      ixy[i] = stencil5(ix[om2 + x], ix[om1 + x], ix[op1 + x], ix[op2 + x]);
      iyy[i] = stencil5(iy[om2 + x], iy[om1 + x], iy[op1 + x], iy[op2 + x]);
    }
  }
}

// warp: I2 and its derivatives at x + w (bilinear), minus I1's, as the
// linearised data term's coefficients. The derivatives were computed with
// the border mode, so reads near the edge are clamped or mirrored; a point
// that leaves frame 2 altogether has no data to match.
struct BilinearTap {
  std::size_t i00, i01, i10, i11;
  float fx, fy;
  float sample(const float* p) const {
    const float top = (1.0f - fx) * p[i00] + fx * p[i01];
    const float bottom = (1.0f - fx) * p[i10] + fx * p[i11];
    return (1.0f - fy) * top + fy * bottom;
  }
};

// The same weights and order as bilinear().
inline BilinearTap bilinearTap(int w, int h, float x, float y) {
  const int x0 = static_cast<int>(std::floor(x)), y0 = static_cast<int>(std::floor(y));
  const int x1 = std::min(x0 + 1, w - 1), y1 = std::min(y0 + 1, h - 1);
  const std::size_t r0 = static_cast<std::size_t>(y0) * w, r1 = static_cast<std::size_t>(y1) * w;
  return {r0 + x0, r0 + x1, r1 + x0, r1 + x1, x - static_cast<float>(x0), y - static_cast<float>(y0)};
}

void warp(const float* i1, const float* i2, const float* grad1, const float* grad2, const float* flow,
          float* terms, int w, int h, Rows rows) {
  const std::size_t n = static_cast<std::size_t>(w) * h;
  const int y0 = rows.y0, y1 = rows.y1;
  for (int y = y0; y < y1; ++y) {
    for (int x = 0; x < w; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * w + x;
      const float cx = static_cast<float>(x) + flow[i];
      const float cy = static_cast<float>(y) + flow[n + i];
      if (!(cx >= 0.0f && cy >= 0.0f && cx <= static_cast<float>(w - 1) && cy <= static_cast<float>(h - 1))) {
        // Warped out of frame 2: no data term here (all its coefficients
        // vanish); the smoothness term fills the flow in.
        for (int k = 0; k < kTerms; ++k) terms[k * n + i] = 0.0f;
        continue;
      }
      const BilinearTap t = bilinearTap(w, h, cx, cy);
      const float i2x = t.sample(grad2);
      const float i2y = t.sample(grad2 + n);
      terms[kIz * n + i] = t.sample(i2) - i1[i];
      terms[kIx * n + i] = i2x;
      terms[kIy * n + i] = i2y;
      terms[kIxx * n + i] = t.sample(grad2 + 2 * n);
      terms[kIxy * n + i] = t.sample(grad2 + 3 * n);
      terms[kIyy * n + i] = t.sample(grad2 + 4 * n);
      terms[kIxz * n + i] = i2x - grad1[i];
      terms[kIyz * n + i] = i2y - grad1[n + i];
    }
  }
}

// robust: Psi' of the data term at the current increment, the data part of
// the 2x2 system, and Psi' of the smoothness term from central differences
// of u + du, v + dv.
void robust(const float* terms, const float* flow, const float* dflow, float* coef, int w, int h, float gamma,
            float eps2, Border b, Rows rows) {
  const std::size_t n = static_cast<std::size_t>(w) * h;
  const float* u = flow;
  const float* v = flow + n;
  const float* du = dflow;
  const float* dv = dflow + n;
  const int y0 = rows.y0, y1 = rows.y1;
  for (int y = y0; y < y1; ++y) {
    const std::size_t rn = static_cast<std::size_t>(borderIndex(y - 1, h, b.mirror)) * w;
    const std::size_t rs = static_cast<std::size_t>(borderIndex(y + 1, h, b.mirror)) * w;
    const std::size_t ro = static_cast<std::size_t>(y) * w;
    // e, wi: the east and west neighbours (border mode at the two ends).
    const auto pixel = [&](int x, std::size_t e, std::size_t wi) {
      const std::size_t i = ro + x;
      const float iz = terms[kIz * n + i], ix = terms[kIx * n + i], iy = terms[kIy * n + i];
      const float ixx = terms[kIxx * n + i], ixy = terms[kIxy * n + i], iyy = terms[kIyy * n + i];
      const float ixz = terms[kIxz * n + i], iyz = terms[kIyz * n + i];
      const float a = du[i], c = dv[i];
      const float dz = iz + ix * a + iy * c;
      const float dxz = ixz + ixx * a + ixy * c;
      const float dyz = iyz + ixy * a + iyy * c;
      const float psiD = 1.0f / std::sqrt(dz * dz + gamma * (dxz * dxz + dyz * dyz) + eps2);
      const float g = gamma * psiD;
      coef[kA11 * n + i] = psiD * ix * ix + g * (ixx * ixx + ixy * ixy);
      coef[kA22 * n + i] = psiD * iy * iy + g * (ixy * ixy + iyy * iyy);
      coef[kA12 * n + i] = psiD * ix * iy + g * (ixx * ixy + ixy * iyy);
      coef[kB1 * n + i] = -(psiD * ix * iz + g * (ixx * ixz + ixy * iyz));
      coef[kB2 * n + i] = -(psiD * iy * iz + g * (ixy * ixz + iyy * iyz));

      const std::size_t s = rs + x, no = rn + x;
      const float ux = 0.5f * ((u[e] + du[e]) - (u[wi] + du[wi]));
      const float uy = 0.5f * ((u[s] + du[s]) - (u[no] + du[no]));
      const float vx = 0.5f * ((v[e] + dv[e]) - (v[wi] + dv[wi]));
      const float vy = 0.5f * ((v[s] + dv[s]) - (v[no] + dv[no]));
      coef[kPsiS * n + i] = 1.0f / std::sqrt(ux * ux + uy * uy + vx * vx + vy * vy + eps2);
    };
    const auto edge = [&](int x) {
      pixel(x, ro + borderIndex(x + 1, w, b.mirror), ro + borderIndex(x - 1, w, b.mirror));
    };
    edge(0);
    for (int x = 1; x < w - 1; ++x) pixel(x, ro + x + 1, ro + x - 1);
    edge(w - 1);
  }
}

// smoothness: edge weights alpha (psi_i + psi_j) / 2 to the four
// neighbours (0 across the border: Neumann), the divergence of the current
// flow into the right-hand side and the inverse of the diagonal, written as
// the pixel's SOR record.
void smoothness(const float* flow, const float* coef, const Checker& ck, int w, int h, float alpha,
                Rows rows) {
  const std::size_t n = static_cast<std::size_t>(w) * h;
  const float* u = flow;
  const float* v = flow + n;
  const float* psi = coef + kPsiS * n;
  const int y0 = rows.y0, y1 = rows.y1;
  for (int y = y0; y < y1; ++y) {
    // One pixel with its neighbour indices (the pixel itself across the
    // border, where the weight is 0).
    const auto pixel = [&](int x, std::size_t i, float we, float ww, float ws, float wn, std::size_t e,
                           std::size_t wi, std::size_t s, std::size_t no) {
      const float divU = we * (u[e] - u[i]) + ww * (u[wi] - u[i]) + ws * (u[s] - u[i]) + wn * (u[no] - u[i]);
      const float divV = we * (v[e] - v[i]) + ww * (v[wi] - v[i]) + ws * (v[s] - v[i]) + wn * (v[no] - v[i]);
      const float sum = we + ww + ws + wn;
      const int c = (x + y) & 1;
      const std::size_t q = ck.index(x, y);
      ck.field(c, kWE)[q] = we;
      ck.field(c, kWW)[q] = ww;
      ck.field(c, kWS)[q] = ws;
      ck.field(c, kWN)[q] = wn;
      ck.field(c, kCA12)[q] = coef[kA12 * n + i];
      ck.field(c, kCB1)[q] = coef[kB1 * n + i] + divU;
      ck.field(c, kCB2)[q] = coef[kB2 * n + i] + divV;
      // The SOR sweeps multiply by the inverse diagonal (no divisions in the hot loop).
      ck.field(c, kInvD1)[q] = 1.0f / (coef[kA11 * n + i] + sum);
      ck.field(c, kInvD2)[q] = 1.0f / (coef[kA22 * n + i] + sum);
    };
    const auto generic = [&](int x) {
      const std::size_t i = static_cast<std::size_t>(y) * w + x;
      const float we = x + 1 < w ? alpha * (0.5f * (psi[i] + psi[i + 1])) : 0.0f;
      const float ww = x > 0 ? alpha * (0.5f * (psi[i - 1] + psi[i])) : 0.0f;
      const float ws = y + 1 < h ? alpha * (0.5f * (psi[i] + psi[i + w])) : 0.0f;
      const float wn = y > 0 ? alpha * (0.5f * (psi[i - w] + psi[i])) : 0.0f;
      pixel(x, i, we, ww, ws, wn, x + 1 < w ? i + 1 : i, x > 0 ? i - 1 : i, y + 1 < h ? i + w : i,
            y > 0 ? i - w : i);
    };
    if (y == 0 || y == h - 1) {
      for (int x = 0; x < w; ++x) generic(x);
      continue;
    }
    generic(0);
    const std::size_t row = static_cast<std::size_t>(y) * w;
    for (int x = 1; x < w - 1; ++x) {
      const std::size_t i = row + x;
      pixel(x, i, alpha * (0.5f * (psi[i] + psi[i + 1])), alpha * (0.5f * (psi[i - 1] + psi[i])),
            alpha * (0.5f * (psi[i] + psi[i + w])), alpha * (0.5f * (psi[i - w] + psi[i])), i + 1, i - 1,
            i + w, i - w);
    }
    generic(w - 1);
  }
}

// One row of a half-sweep: n pixels of one colour, their records at index
// j of the row's arrays and their neighbours' increments at j of duE, duW,
// duS, duN (and dv*) in the other colour's arrays. Separate restrict
// pointers let the compiler vectorise the loop.
void sorRow(int count, float omega, float* __restrict du, float* __restrict dv, const float* __restrict duE,
            const float* __restrict duW, const float* __restrict duS, const float* __restrict duN,
            const float* __restrict dvE, const float* __restrict dvW, const float* __restrict dvS,
            const float* __restrict dvN, const float* __restrict wE, const float* __restrict wW,
            const float* __restrict wS, const float* __restrict wN, const float* __restrict a12,
            const float* __restrict b1, const float* __restrict b2, const float* __restrict d1,
            const float* __restrict d2) {
  for (int j = 0; j < count; ++j) {
    const float su = wE[j] * duE[j] + wW[j] * duW[j] + wS[j] * duS[j] + wN[j] * duN[j];
    const float sv = wE[j] * dvE[j] + wW[j] * dvW[j] + wS[j] * dvS[j] + wN[j] * dvN[j];
    const float u1 = (1.0f - omega) * du[j] + omega * ((b1[j] - a12[j] * dv[j] + su) * d1[j]);
    du[j] = u1;
    dv[j] = (1.0f - omega) * dv[j] + omega * ((b2[j] - a12[j] * u1 + sv) * d2[j]);
  }
}

// sor: one half-sweep of red-black SOR over the pixels of one colour
// ((x + y) % 2 == parity). Their neighbours all have the other colour, so
// the half-sweep's updates are independent and any execution order gives
// the same result as the GPU's.
void sor(const Checker& ck, int w, float omega, int parity, Rows rows) {
  const int c = parity, o = 1 - parity;
  for (int y = rows.y0; y < rows.y1; ++y) {
    // This colour's first column in the row; its east neighbour (x + 1)
    // sits at the same compact index when `first` is 0, one further when 1.
    const int first = (y + parity) & 1;
    const std::size_t q = ck.index(first, y);
    const std::size_t e = q + static_cast<std::size_t>(first), wi = e - 1;
    const std::size_t s = q + ck.stride, no = q - ck.stride;
    const float* duO = ck.field(o, kDU);
    const float* dvO = ck.field(o, kDV);
    sorRow((w - first + 1) / 2, omega, ck.field(c, kDU) + q, ck.field(c, kDV) + q, duO + e, duO + wi, duO + s,
           duO + no, dvO + e, dvO + wi, dvO + s, dvO + no, ck.field(c, kWE) + q, ck.field(c, kWW) + q,
           ck.field(c, kWS) + q, ck.field(c, kWN) + q, ck.field(c, kCA12) + q, ck.field(c, kCB1) + q,
           ck.field(c, kCB2) + q, ck.field(c, kInvD1) + q, ck.field(c, kInvD2) + q);
  }
}

// The increment back into the planar dflow (for robust() and update()).
void unpack(const Checker& ck, float* dflow, int w, int h, Rows rows) {
  const std::size_t n = static_cast<std::size_t>(w) * h;
  for (int y = rows.y0; y < rows.y1; ++y) {
    for (int x = 0; x < w; ++x) {
      const int c = (x + y) & 1;
      const std::size_t i = static_cast<std::size_t>(y) * w + x, q = ck.index(x, y);
      dflow[i] = ck.field(c, kDU)[q];
      dflow[n + i] = ck.field(c, kDV)[q];
    }
  }
}

// update: w += dw.
void update(float* flow, const float* dflow, int w, int h, Rows rows) {
  const std::size_t n = static_cast<std::size_t>(w) * h;
  const std::size_t a = static_cast<std::size_t>(rows.y0) * w, e = static_cast<std::size_t>(rows.y1) * w;
  for (std::size_t i = a; i < e; ++i) {
    flow[i] += dflow[i];
    flow[n + i] += dflow[n + i];
  }
}

// Sets the increment to 0 on the band's rows: both planes of dflow and the
// checkerboard du, dv with their margins (the first band also clears the
// top margin row, the last one the bottom).
void zero(float* dflow, const Checker& ck, int w, int h, Rows rows) {
  const std::size_t n = static_cast<std::size_t>(w) * h;
  const std::size_t a = static_cast<std::size_t>(rows.y0) * w, e = static_cast<std::size_t>(rows.y1) * w;
  std::fill(dflow + a, dflow + e, 0.0f);
  std::fill(dflow + n + a, dflow + n + e, 0.0f);
  const std::size_t r0 = rows.y0 == 0 ? 0 : static_cast<std::size_t>(rows.y0) + 1;
  const std::size_t r1 = static_cast<std::size_t>(rows.y1) + (rows.y1 == h ? 2 : 1);
  for (int c = 0; c < 2; ++c) {
    for (int f : {kDU, kDV})
      std::fill(ck.field(c, f) + r0 * ck.stride, ck.field(c, f) + r1 * ck.stride, 0.0f);
  }
}

// upsample: bilinear prolongation of the coarse flow, scaled by the size
// ratio per axis.
void upsample(const float* coarse, int wc, int hc, float* fine, int wf, int hf) {
  const std::size_t nc = static_cast<std::size_t>(wc) * hc, nf = static_cast<std::size_t>(wf) * hf;
  const float sx = static_cast<float>(wc) / static_cast<float>(wf);
  const float sy = static_cast<float>(hc) / static_cast<float>(hf);
  const float gx = static_cast<float>(wf) / static_cast<float>(wc);
  const float gy = static_cast<float>(hf) / static_cast<float>(hc);
  forRows(wf, hf, [&](Rows rows) {
    const int y0 = rows.y0, y1 = rows.y1;
    for (int y = y0; y < y1; ++y) {
      const float cy =
          std::clamp((static_cast<float>(y) + 0.5f) * sy - 0.5f, 0.0f, static_cast<float>(hc - 1));
      for (int x = 0; x < wf; ++x) {
        const float cx =
            std::clamp((static_cast<float>(x) + 0.5f) * sx - 0.5f, 0.0f, static_cast<float>(wc - 1));
        const std::size_t i = static_cast<std::size_t>(y) * wf + x;
        fine[i] = bilinear(coarse, wc, hc, cx, cy) * gx;
        fine[nf + i] = bilinear(coarse + nc, wc, hc, cx, cy) * gy;
      }
    }
  });
}

struct Layout {
  std::vector<FlowLevel> levels;
  std::vector<std::size_t> i1, i2;  // offsets of the pyramid images
  std::size_t tmp, tmp2, grad1, grad2, terms, coef, flowA, flowB, dflow, checker, total;
  std::size_t checkerStride, checkerPlane;
};

Layout layout(const FlowParams& params, int width, int height) {
  Layout l;
  l.levels = flowPyramid(params, width, height);
  const std::size_t n0 = static_cast<std::size_t>(width) * height;
  std::size_t at = 0;
  for (const FlowLevel& lv : l.levels) {
    const std::size_t n = static_cast<std::size_t>(lv.width) * lv.height;
    l.i1.push_back(at);
    at += n;
    l.i2.push_back(at);
    at += n;
  }
  auto take = [&](std::size_t planes) {
    const std::size_t o = at;
    at += planes * n0;
    return o;
  };
  l.tmp = take(1);
  l.tmp2 = take(1);
  l.grad1 = take(2);
  l.grad2 = take(5);
  l.terms = take(kTerms);
  l.coef = take(kCoefs);
  l.flowA = take(2);
  l.flowB = take(2);
  l.dflow = take(2);
  l.checkerStride = static_cast<std::size_t>(width + 1) / 2 + 2;
  l.checkerPlane = (static_cast<std::size_t>(height) + 2) * l.checkerStride;
  l.checker = at;
  at += 2 * kFields * l.checkerPlane;
  l.total = at;
  return l;
}

}  // namespace

std::size_t opticalFlowScratchFloats(const FlowParams& params, int width, int height) {
  return layout(params, width, height).total;
}

void opticalFlow(const float* frame1, const float* frame2, int width, int height, const FlowParams& params,
                 float* scratch, float* flowOut) {
  const Layout l = layout(params, width, height);
  const Border b{params.border == FlowBorder::Mirror};
  const int nl = static_cast<int>(l.levels.size());
  float* tmp = scratch + l.tmp;
  float* tmp2 = scratch + l.tmp2;

  // Pyramid: pre-smoothing at full size, then blur + resample per level.
  const std::vector<float> pre = flowGaussianTaps(params.presmooth);
  const std::vector<float> aa = flowGaussianTaps(flowAntiAliasSigma(params.eta));
  const float* frames[2] = {frame1, frame2};
  const std::vector<std::size_t>* pyr[2] = {&l.i1, &l.i2};
  for (int f = 0; f < 2; ++f) {
    blurRows(frames[f], tmp, width, height, pre, b);
    blurCols(tmp, scratch + (*pyr[f])[0], width, height, pre, b);
    for (int k = 1; k < nl; ++k) {
      const FlowLevel& up = l.levels[k - 1];
      const FlowLevel& lv = l.levels[k];
      blurRows(scratch + (*pyr[f])[k - 1], tmp, up.width, up.height, aa, b);
      blurCols(tmp, tmp2, up.width, up.height, aa, b);
      downsample(tmp2, up.width, up.height, scratch + (*pyr[f])[k], lv.width, lv.height);
    }
  }

  float* flow = scratch + l.flowA;
  float* other = scratch + l.flowB;
  float* dflow = scratch + l.dflow;
  float* grad1 = scratch + l.grad1;
  float* grad2 = scratch + l.grad2;
  float* terms = scratch + l.terms;
  float* coef = scratch + l.coef;
  const Checker ck{scratch + l.checker, l.checkerStride, l.checkerPlane};
  const float eps2 = params.epsilon * params.epsilon;
  for (int k = nl - 1; k >= 0; --k) {
    const int w = l.levels[k].width, h = l.levels[k].height;
    const std::size_t n = static_cast<std::size_t>(w) * h;
    if (k == nl - 1) {
      std::fill(flow, flow + 2 * n, 0.0f);
    } else {
      upsample(flow, l.levels[k + 1].width, l.levels[k + 1].height, other, w, h);
      std::swap(flow, other);
    }
    const float* i1 = scratch + l.i1[k];
    const float* i2 = scratch + l.i2[k];
    // The passes of the level in order; each one finishes before the next.
    RowPasses pass(w, h);
    pass([&](Rows r) {
      gradient(i1, grad1, grad1 + n, w, h, b, r);
      gradient(i2, grad2, grad2 + n, w, h, b, r);
    });
    pass([&](Rows r) { hessian(grad2, grad2 + n, grad2 + 2 * n, grad2 + 3 * n, grad2 + 4 * n, w, h, b, r); });
    for (int outer = 0; outer < params.outerIterations; ++outer) {
      pass([&](Rows r) {
        warp(i1, i2, grad1, grad2, flow, terms, w, h, r);
        zero(dflow, ck, w, h, r);
      });
      for (int inner = 0; inner < params.innerIterations; ++inner) {
        pass([&](Rows r) { robust(terms, flow, dflow, coef, w, h, params.gamma, eps2, b, r); });
        pass([&](Rows r) { smoothness(flow, coef, ck, w, h, params.alpha, r); });
        for (int it = 0; it < params.sorIterations; ++it) {
          pass([&](Rows r) { sor(ck, w, params.omega, 0, r); });
          pass([&](Rows r) { sor(ck, w, params.omega, 1, r); });
        }
        pass([&](Rows r) { unpack(ck, dflow, w, h, r); });
      }
      pass([&](Rows r) { update(flow, dflow, w, h, r); });
    }
  }
  // pack: planar u, v -> interleaved 2-channel output.
  const std::size_t n0 = static_cast<std::size_t>(width) * height;
  for (std::size_t i = 0; i < n0; ++i) {
    flowOut[2 * i] = flow[i];
    flowOut[2 * i + 1] = flow[n0 + i];
  }
}

namespace flow_pass {

void blurRows(const float* src, float* dst, int w, int h, const std::vector<float>& taps, bool mirror) {
  cpu::blurRows(src, dst, w, h, taps, Border{mirror});
}

void blurCols(const float* src, float* dst, int w, int h, const std::vector<float>& taps, bool mirror) {
  cpu::blurCols(src, dst, w, h, taps, Border{mirror});
}

void downsample(const float* src, int ws, int hs, float* dst, int wd, int hd) {
  cpu::downsample(src, ws, hs, dst, wd, hd);
}

void upsample(const float* coarse, int wc, int hc, float* fine, int wf, int hf) {
  cpu::upsample(coarse, wc, hc, fine, wf, hf);
}

void gradient(const float* src, float* dx, float* dy, int w, int h, bool mirror) {
  cpu::gradient(src, dx, dy, w, h, Border{mirror}, Rows{0, h});
}

}  // namespace flow_pass

}  // namespace strand::cpu
