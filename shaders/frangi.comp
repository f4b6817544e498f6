#version 450
#extension GL_GOOGLE_include_directive : require
// Hessian + Frangi vesselness with ridge direction (Jackson 2016, Eq. 3.1).
// Twin of kernels/frangi.cl and engine/cpu/frangi.cpp; the dispatch order
// and argument lists are in engine/gpu/frangi.cpp, the per-pixel math in
// shaders/frangi_math.glsl.
// entries: rows cols response
//
// rows:     src (w*h) -> rows (3 planes: g0, g1, g2 along x), sampled
//           Gaussian-derivative taps, reflect border; PIX outputs along x
//           per invocation.
// cols:     rows -> hess (3 planes: Hxx, Hxy, Hyy, times sigma^2); optional
//           max of S = |H|_F into maxS[scale] (float bits, atomicMax); PIX
//           outputs along y per invocation.
// response: hess -> V, V' = v1 V, winning scale (max over scales).

layout(local_size_x_id = 0, local_size_y_id = 1) in;

#include "frangi_math.glsl"

// Each invocation computes PIX neighbouring outputs (along x for rows, along
// y for cols) from a sliding window of registers: one new load per tap
// instead of PIX, which is what makes the passes fast on real GPUs and on
// CPU drivers (lavapipe gathers every non-contiguous load).
#define PIX 4
#define PIX_COLS 8

#if defined(ENTRY_ROWS)
layout(std430, set = 0, binding = 0) readonly buffer Src { float src[]; };
layout(std430, set = 0, binding = 1) readonly buffer Taps { float taps[]; };
layout(std430, set = 0, binding = 2) writeonly buffer Rows { float rows[]; };
layout(push_constant) uniform Params {
  int width;
  int height;
  int radius;
  int tapOffset;
} p;

void main() {
  const int x0 = int(gl_GlobalInvocationID.x) * PIX, y = int(gl_GlobalInvocationID.y);
  if (x0 >= p.width || y >= p.height) return;
  const int r = p.radius, n = 2 * r + 1, base = y * p.width;
  // Even g0, g2 take f(x - j) + f(x + j), odd g1 f(x - j) - f(x + j), as in
  // engine/cpu/frangi.cpp: lo[o] = f(x0 + o - j), hi[o] = f(x0 + o + j) for
  // the current tap j >= 1, each sliding one pixel per tap.
  const float g00 = taps[p.tapOffset + r], g20 = taps[p.tapOffset + 2 * n + r];
  float lo[PIX], hi[PIX], a0[PIX], a1[PIX], a2[PIX];
  for (int o = 0; o < PIX; ++o) {
    const float c = src[base + reflect_index(x0 + o, p.width)];
    a0[o] = c * g00;
    a1[o] = 0.0;
    a2[o] = c * g20;
    lo[o] = src[base + reflect_index(x0 + o - 1, p.width)];
    hi[o] = src[base + reflect_index(x0 + o + 1, p.width)];
  }
  for (int j = 1; j <= r; ++j) {
    const float g0 = taps[p.tapOffset + r + j];
    const float g1 = taps[p.tapOffset + n + r + j];
    const float g2 = taps[p.tapOffset + 2 * n + r + j];
    for (int o = 0; o < PIX; ++o) {
      const float s = lo[o] + hi[o], d = lo[o] - hi[o];
      a0[o] += s * g0;
      a1[o] += d * g1;
      a2[o] += s * g2;
    }
    for (int o = PIX - 1; o > 0; --o) lo[o] = lo[o - 1];
    lo[0] = src[base + reflect_index(x0 - j - 1, p.width)];
    for (int o = 0; o < PIX - 1; ++o) hi[o] = hi[o + 1];
    hi[PIX - 1] = src[base + reflect_index(x0 + PIX + j, p.width)];
  }
  const int plane = p.width * p.height;
  for (int o = 0; o < PIX; ++o) {
    if (x0 + o < p.width) {
      const int i = base + x0 + o;
      rows[i] = a0[o];
      rows[plane + i] = a1[o];
      rows[2 * plane + i] = a2[o];
    }
  }
}
#endif

#if defined(ENTRY_COLS)
layout(std430, set = 0, binding = 0) readonly buffer Rows { float rows[]; };
layout(std430, set = 0, binding = 1) readonly buffer Taps { float taps[]; };
layout(std430, set = 0, binding = 2) writeonly buffer Hess { float hess[]; };
layout(std430, set = 0, binding = 3) buffer MaxS { uint maxS[]; };
layout(push_constant) uniform Params {
  int width;
  int height;
  int radius;
  int tapOffset;
  float sigma2;
  int scaleIndex;
  int computeMax;
} p;
shared uint groupMax;

void main() {
  const int x = int(gl_GlobalInvocationID.x), y0 = int(gl_GlobalInvocationID.y) * PIX_COLS;
  const bool inside = x < p.width && y0 < p.height;
  const bool leader = gl_LocalInvocationIndex == 0u;
  if (leader) groupMax = 0u;
  barrier();
  const int r = p.radius, n = 2 * r + 1, plane = p.width * p.height;
  float s = 0.0;
  if (inside) {
    // The row pass's pairing along y: lo*[o] = plane value at row y0 + o - j,
    // hi*[o] at row y0 + o + j, for the current tap j >= 1.
    const float g00 = taps[p.tapOffset + r], g20 = taps[p.tapOffset + 2 * n + r];
    float lo0[PIX_COLS], lo1[PIX_COLS], lo2[PIX_COLS], hi0[PIX_COLS], hi1[PIX_COLS], hi2[PIX_COLS];
    float hxx[PIX_COLS], hxy[PIX_COLS], hyy[PIX_COLS];
    for (int o = 0; o < PIX_COLS; ++o) {
      const int q = reflect_index(y0 + o, p.height) * p.width + x;
      hxx[o] = rows[2 * plane + q] * g00;
      hxy[o] = 0.0;
      hyy[o] = rows[q] * g20;
      const int ql = reflect_index(y0 + o - 1, p.height) * p.width + x;
      const int qh = reflect_index(y0 + o + 1, p.height) * p.width + x;
      lo0[o] = rows[ql];
      lo1[o] = rows[plane + ql];
      lo2[o] = rows[2 * plane + ql];
      hi0[o] = rows[qh];
      hi1[o] = rows[plane + qh];
      hi2[o] = rows[2 * plane + qh];
    }
    for (int j = 1; j <= r; ++j) {
      const float g0 = taps[p.tapOffset + r + j];
      const float g1 = taps[p.tapOffset + n + r + j];
      const float g2 = taps[p.tapOffset + 2 * n + r + j];
      for (int o = 0; o < PIX_COLS; ++o) {
        hxx[o] += (lo2[o] + hi2[o]) * g0;
        hxy[o] += (lo1[o] - hi1[o]) * g1;
        hyy[o] += (lo0[o] + hi0[o]) * g2;
      }
      for (int o = PIX_COLS - 1; o > 0; --o) {
        lo0[o] = lo0[o - 1];
        lo1[o] = lo1[o - 1];
        lo2[o] = lo2[o - 1];
      }
      const int ql = reflect_index(y0 - j - 1, p.height) * p.width + x;
      lo0[0] = rows[ql];
      lo1[0] = rows[plane + ql];
      lo2[0] = rows[2 * plane + ql];
      for (int o = 0; o < PIX_COLS - 1; ++o) {
        hi0[o] = hi0[o + 1];
        hi1[o] = hi1[o + 1];
        hi2[o] = hi2[o + 1];
      }
      const int qh = reflect_index(y0 + PIX_COLS + j, p.height) * p.width + x;
      hi0[PIX_COLS - 1] = rows[qh];
      hi1[PIX_COLS - 1] = rows[plane + qh];
      hi2[PIX_COLS - 1] = rows[2 * plane + qh];
    }
    for (int o = 0; o < PIX_COLS; ++o) {
      if (y0 + o < p.height) {
        const float a = hxx[o] * p.sigma2, b = hxy[o] * p.sigma2, c = hyy[o] * p.sigma2;
        const int i = (y0 + o) * p.width + x;
        hess[i] = a;
        hess[plane + i] = b;
        hess[2 * plane + i] = c;
        s = max(s, hessian_norm(a, b, c));
      }
    }
  }
  if (p.computeMax != 0) {
    // S >= 0, so its float bits order like unsigned integers.
    atomicMax(groupMax, floatBitsToUint(s));
    barrier();
    if (leader) atomicMax(maxS[p.scaleIndex], groupMax);
  }
}
#endif

#if defined(ENTRY_RESPONSE)
layout(std430, set = 0, binding = 0) readonly buffer Hess { float hess[]; };
layout(std430, set = 0, binding = 1) readonly buffer MaxS { uint maxS[]; };
layout(std430, set = 0, binding = 2) buffer Vesselness { float vessel[]; };
layout(std430, set = 0, binding = 3) buffer Direction { float dir[]; };
layout(std430, set = 0, binding = 4) buffer Scale { float scale[]; };
layout(push_constant) uniform Params {
  int width;
  int height;
  float beta;
  float c;
  int cAuto;
  float polaritySign;
  int scaleIndex;
} p;

void main() {
  const int x = int(gl_GlobalInvocationID.x), y = int(gl_GlobalInvocationID.y);
  if (x >= p.width || y >= p.height) return;
  const int plane = p.width * p.height, i = y * p.width + x;
  const float hxx = hess[i], hxy = hess[plane + i], hyy = hess[2 * plane + i];
  const float c = p.cAuto != 0 ? frangi_auto_c(uintBitsToFloat(maxS[p.scaleIndex])) : p.c;
  const FrangiPixel px = frangi_pixel(hxx, hxy, hyy, p.beta, c, p.polaritySign);
  const float v = px.v;
  if (p.scaleIndex == 0 || v > vessel[i]) {
    vessel[i] = v;
    dir[2 * i] = px.dir.x * v;
    dir[2 * i + 1] = px.dir.y * v;
    scale[i] = float(p.scaleIndex);
  }
}
#endif
