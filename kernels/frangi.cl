// Hessian + Frangi vesselness with ridge direction (Jackson 2016, Eq. 3.1).
// Twin of shaders/frangi.comp and engine/cpu/frangi.cpp; the dispatch order
// and argument lists are in engine/gpu/frangi.cpp, the per-pixel math in
// shaders/frangi_math.glsl.
// entries: rows cols response

#include "common.clh"
#include "frangi_math.glsl"

// Each work item computes PIX neighbouring outputs (along x for rows, along
// y for cols) from a sliding window of registers: one new load per tap
// instead of PIX (see shaders/frangi.comp).
#define PIX 4
#define PIX_COLS 8

KERNEL void frangi_rows(__global const float* src, __global const float* taps, __global float* rows,
                        int width, int height, int radius, int tapOffset) {
  const int x0 = get_global_id(0) * PIX, y = get_global_id(1);
  if (x0 >= width || y >= height) return;
  const int r = radius, n = 2 * r + 1, base = y * width;
  float f[PIX];
  for (int o = 0; o < PIX; ++o) f[o] = src[base + reflect_index(x0 + o + r, width)];
  float a0[PIX], a1[PIX], a2[PIX];
  for (int o = 0; o < PIX; ++o) {
    a0[o] = 0.0f;
    a1[o] = 0.0f;
    a2[o] = 0.0f;
  }
  for (int j = -r; j <= r; ++j) {
    const float g0 = taps[tapOffset + j + r];
    const float g1 = taps[tapOffset + n + j + r];
    const float g2 = taps[tapOffset + 2 * n + j + r];
    for (int o = 0; o < PIX; ++o) {
      a0[o] += f[o] * g0;
      a1[o] += f[o] * g1;
      a2[o] += f[o] * g2;
    }
    for (int o = PIX - 1; o > 0; --o) f[o] = f[o - 1];
    f[0] = src[base + reflect_index(x0 - j - 1, width)];
  }
  const int plane = width * height;
  for (int o = 0; o < PIX; ++o) {
    if (x0 + o < width) {
      const int i = base + x0 + o;
      rows[i] = a0[o];
      rows[plane + i] = a1[o];
      rows[2 * plane + i] = a2[o];
    }
  }
}

KERNEL void frangi_cols(__global const float* rows, __global const float* taps, __global float* hess,
                        __global uint* maxS, int width, int height, int radius, int tapOffset, float sigma2,
                        int scaleIndex, int computeMax) {
  __local uint groupMax;
  const int x = get_global_id(0), y0 = get_global_id(1) * PIX_COLS;
  const bool inside = x < width && y0 < height;
  const bool leader = get_local_id(0) == 0 && get_local_id(1) == 0;
  if (leader) groupMax = 0u;
  barrier(CLK_LOCAL_MEM_FENCE);
  const int r = radius, n = 2 * r + 1, plane = width * height;
  float s = 0.0f;
  if (inside) {
    float r0[PIX_COLS], r1[PIX_COLS], r2[PIX_COLS];
    for (int o = 0; o < PIX_COLS; ++o) {
      const int q = reflect_index(y0 + o + r, height) * width + x;
      r0[o] = rows[q];
      r1[o] = rows[plane + q];
      r2[o] = rows[2 * plane + q];
    }
    float hxx[PIX_COLS], hxy[PIX_COLS], hyy[PIX_COLS];
    for (int o = 0; o < PIX_COLS; ++o) {
      hxx[o] = 0.0f;
      hxy[o] = 0.0f;
      hyy[o] = 0.0f;
    }
    for (int j = -r; j <= r; ++j) {
      const float g0 = taps[tapOffset + j + r];
      const float g1 = taps[tapOffset + n + j + r];
      const float g2 = taps[tapOffset + 2 * n + j + r];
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
      const int q = reflect_index(y0 - j - 1, height) * width + x;
      r0[0] = rows[q];
      r1[0] = rows[plane + q];
      r2[0] = rows[2 * plane + q];
    }
    for (int o = 0; o < PIX_COLS; ++o) {
      if (y0 + o < height) {
        const float a = hxx[o] * sigma2, b = hxy[o] * sigma2, c = hyy[o] * sigma2;
        const int i = (y0 + o) * width + x;
        hess[i] = a;
        hess[plane + i] = b;
        hess[2 * plane + i] = c;
        s = fmax(s, hessian_norm(a, b, c));
      }
    }
  }
  if (computeMax != 0) {
    // S >= 0, so its float bits order like unsigned integers.
    atomic_max(&groupMax, as_uint(s));
    barrier(CLK_LOCAL_MEM_FENCE);
    if (leader) atomic_max(&maxS[scaleIndex], groupMax);
  }
}

KERNEL void frangi_response(__global const float* hess, __global const uint* maxS, __global float* vessel,
                            __global float* dir, __global float* scale, int width, int height, float beta,
                            float cParam, int cAuto, float polaritySign, int scaleIndex) {
  const int x = get_global_id(0), y = get_global_id(1);
  if (x >= width || y >= height) return;
  const int plane = width * height, i = y * width + x;
  const float hxx = hess[i], hxy = hess[plane + i], hyy = hess[2 * plane + i];
  const float c = cAuto != 0 ? frangi_auto_c(as_float(maxS[scaleIndex])) : cParam;
  const FrangiPixel px = frangi_pixel(hxx, hxy, hyy, beta, c, polaritySign);
  const float v = px.v;
  if (scaleIndex == 0 || v > vessel[i]) {
    vessel[i] = v;
    dir[2 * i] = px.dir.x * v;
    dir[2 * i + 1] = px.dir.y * v;
    scale[i] = (float)scaleIndex;
  }
}
