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
  // f[o] = f(x0 + o - j) for the current tap j, starting at j = -r.
  float f[PIX];
  for (int o = 0; o < PIX; ++o) f[o] = src[base + reflect_index(x0 + o + r, p.width)];
  float a0[PIX], a1[PIX], a2[PIX];
  for (int o = 0; o < PIX; ++o) {
    a0[o] = 0.0;
    a1[o] = 0.0;
    a2[o] = 0.0;
  }
  for (int j = -r; j <= r; ++j) {
    const float g0 = taps[p.tapOffset + j + r];
    const float g1 = taps[p.tapOffset + n + j + r];
    const float g2 = taps[p.tapOffset + 2 * n + j + r];
    for (int o = 0; o < PIX; ++o) {
      a0[o] += f[o] * g0;
      a1[o] += f[o] * g1;
      a2[o] += f[o] * g2;
    }
    for (int o = PIX - 1; o > 0; --o) f[o] = f[o - 1];
    f[0] = src[base + reflect_index(x0 - j - 1, p.width)];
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
    // r0/r1/r2[o] = plane value at row y0 + o - j, starting at j = -r.
    float r0[PIX_COLS], r1[PIX_COLS], r2[PIX_COLS];
    for (int o = 0; o < PIX_COLS; ++o) {
      const int q = reflect_index(y0 + o + r, p.height) * p.width + x;
      r0[o] = rows[q];
      r1[o] = rows[plane + q];
      r2[o] = rows[2 * plane + q];
    }
    float hxx[PIX_COLS], hxy[PIX_COLS], hyy[PIX_COLS];
    for (int o = 0; o < PIX_COLS; ++o) {
      hxx[o] = 0.0;
      hxy[o] = 0.0;
      hyy[o] = 0.0;
    }
    for (int j = -r; j <= r; ++j) {
      const float g0 = taps[p.tapOffset + j + r];
      const float g1 = taps[p.tapOffset + n + j + r];
      const float g2 = taps[p.tapOffset + 2 * n + j + r];
      for (int o = 0; o < PIX_COLS; ++o) {
        hxx[o] += r2[o] * g0;
        hxy[o] += r1[o] * g1;
        hyy[o] += r0[o] * g2;
      }
      for (int o = PIX_COLS - 1; o > 0; --o) {
        r0[o] = r0[o - 1];
        r1[o] = r1[o - 1];
        r2[o] = r2[o - 1];
      }
      const int q = reflect_index(y0 - j - 1, p.height) * p.width + x;
      r0[0] = rows[q];
      r1[0] = rows[plane + q];
      r2[0] = rows[2 * plane + q];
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
