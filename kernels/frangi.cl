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
  // Even g0, g2 take f(x - j) + f(x + j), odd g1 f(x - j) - f(x + j), as in
  // engine/cpu/frangi.cpp: lo[o] = f(x0 + o - j), hi[o] = f(x0 + o + j) for
  // the current tap j >= 1, each sliding one pixel per tap.
  const float g00 = taps[tapOffset + r], g20 = taps[tapOffset + 2 * n + r];
  float lo[PIX], hi[PIX], a0[PIX], a1[PIX], a2[PIX];
  for (int o = 0; o < PIX; ++o) {
    const float c = src[base + reflect_index(x0 + o, width)];
    a0[o] = c * g00;
    a1[o] = 0.0f;
    a2[o] = c * g20;
    lo[o] = src[base + reflect_index(x0 + o - 1, width)];
    hi[o] = src[base + reflect_index(x0 + o + 1, width)];
  }
  for (int j = 1; j <= r; ++j) {
    const float g0 = taps[tapOffset + r + j];
    const float g1 = taps[tapOffset + n + r + j];
    const float g2 = taps[tapOffset + 2 * n + r + j];
    for (int o = 0; o < PIX; ++o) {
      const float s = lo[o] + hi[o], d = lo[o] - hi[o];
      a0[o] += s * g0;
      a1[o] += d * g1;
      a2[o] += s * g2;
    }
    for (int o = PIX - 1; o > 0; --o) lo[o] = lo[o - 1];
    lo[0] = src[base + reflect_index(x0 - j - 1, width)];
    for (int o = 0; o < PIX - 1; ++o) hi[o] = hi[o + 1];
    hi[PIX - 1] = src[base + reflect_index(x0 + PIX + j, width)];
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
    // The row pass's pairing along y: lo*[o] = plane value at row y0 + o - j,
    // hi*[o] at row y0 + o + j, for the current tap j >= 1.
    const float g00 = taps[tapOffset + r], g20 = taps[tapOffset + 2 * n + r];
    float lo0[PIX_COLS], lo1[PIX_COLS], lo2[PIX_COLS], hi0[PIX_COLS], hi1[PIX_COLS], hi2[PIX_COLS];
    float hxx[PIX_COLS], hxy[PIX_COLS], hyy[PIX_COLS];
    for (int o = 0; o < PIX_COLS; ++o) {
      const int q = reflect_index(y0 + o, height) * width + x;
      hxx[o] = rows[2 * plane + q] * g00;
      hxy[o] = 0.0f;
      hyy[o] = rows[q] * g20;
      const int ql = reflect_index(y0 + o - 1, height) * width + x;
      const int qh = reflect_index(y0 + o + 1, height) * width + x;
      lo0[o] = rows[ql];
      lo1[o] = rows[plane + ql];
      lo2[o] = rows[2 * plane + ql];
      hi0[o] = rows[qh];
      hi1[o] = rows[plane + qh];
      hi2[o] = rows[2 * plane + qh];
    }
    for (int j = 1; j <= r; ++j) {
      const float g0 = taps[tapOffset + r + j];
      const float g1 = taps[tapOffset + n + r + j];
      const float g2 = taps[tapOffset + 2 * n + r + j];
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
      const int ql = reflect_index(y0 - j - 1, height) * width + x;
      lo0[0] = rows[ql];
      lo1[0] = rows[plane + ql];
      lo2[0] = rows[2 * plane + ql];
      for (int o = 0; o < PIX_COLS - 1; ++o) {
        hi0[o] = hi0[o + 1];
        hi1[o] = hi1[o + 1];
        hi2[o] = hi2[o + 1];
      }
      const int qh = reflect_index(y0 + PIX_COLS + j, height) * width + x;
      hi0[PIX_COLS - 1] = rows[qh];
      hi1[PIX_COLS - 1] = rows[plane + qh];
      hi2[PIX_COLS - 1] = rows[2 * plane + qh];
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
