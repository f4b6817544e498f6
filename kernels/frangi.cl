// Hessian + Frangi vesselness with ridge direction (Jackson 2016, Eq. 3.1).
// Twin of shaders/frangi.comp and engine/cpu/frangi.cpp; the dispatch order
// and argument lists are in engine/gpu/frangi.cpp.
// entries: rows cols response

// No fused multiply-add contraction: the cpu reference rounds every product.
#pragma OPENCL FP_CONTRACT OFF

#ifndef LOCAL_X
#define LOCAL_X 16
#endif
#ifndef LOCAL_Y
#define LOCAL_Y 16
#endif

inline int reflect_index(int i, int n) {
  if (i < 0) i = -i - 1;
  if (i >= n) i = 2 * n - 1 - i;
  return clamp(i, 0, n - 1);
}

// Each work item computes PIX neighbouring outputs (along x for rows, along
// y for cols) from a sliding window of registers: one new load per tap
// instead of PIX (see shaders/frangi.comp).
#define PIX 4
#define PIX_COLS 8

__kernel __attribute__((reqd_work_group_size(LOCAL_X, LOCAL_Y, 1)))
void frangi_rows(__global const float* src, __global const float* taps, __global float* rows,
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

__kernel __attribute__((reqd_work_group_size(LOCAL_X, LOCAL_Y, 1)))
void frangi_cols(__global const float* rows, __global const float* taps, __global float* hess,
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
        s = fmax(s, sqrt(a * a + 2.0f * b * b + c * c));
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

// 1 - exp(-x) without cancellation for small x (see frangi_math.hpp).
inline float one_minus_exp_neg(float x) {
  return x < 1e-3f ? x * (1.0f - x * (0.5f - x * (1.0f / 6.0f))) : 1.0f - exp(-x);
}

__kernel __attribute__((reqd_work_group_size(LOCAL_X, LOCAL_Y, 1)))
void frangi_response(__global const float* hess, __global const uint* maxS, __global float* vessel,
                     __global float* dir, __global float* scale, int width, int height, float beta,
                     float cParam, int cAuto, float polaritySign, int scaleIndex) {
  const int x = get_global_id(0), y = get_global_id(1);
  if (x >= width || y >= height) return;
  const int plane = width * height, i = y * width + x;
  const float hxx = hess[i], hxy = hess[plane + i], hyy = hess[2 * plane + i];
  float c = cParam;
  if (cAuto != 0) {
    const float m = as_float(maxS[scaleIndex]);
    c = m > 0.0f ? 0.5f * m : 1.0f;
  }
  // Same steps as engine/core/frangi_math.hpp.
  const float half_tr = 0.5f * (hxx + hyy);
  const float d = 0.5f * (hxx - hyy);
  const float rr = sqrt(d * d + hxy * hxy);
  const float mu_p = half_tr + rr, mu_m = half_tr - rr;
  const bool p_is_l2 = fabs(mu_p) >= fabs(mu_m);
  const float l2 = p_is_l2 ? mu_p : mu_m;
  const float l1 = p_is_l2 ? mu_m : mu_p;
  const float s2 = l1 * l1 + l2 * l2;
  float v = 0.0f;
  if (polaritySign * l2 < 0.0f) {
    const float rb = l1 / l2;
    v = exp(-(rb * rb) / (2.0f * beta * beta)) * one_minus_exp_neg(s2 / (2.0f * c * c));
  }
  const float sr = p_is_l2 ? -rr : rr;
  const float2 a = (float2)(hxy, -d + sr), b = (float2)(d + sr, hxy);
  const float na = dot(a, a), nb = dot(b, b);
  float2 e = na >= nb ? a : b;
  const float nn = fmax(na, nb);
  if (nn > 1e-30f) {
    e *= 1.0f / sqrt(nn);
    if (e.x < 0.0f || (e.x == 0.0f && e.y < 0.0f)) e = -e;
  } else {
    e = (float2)(1.0f, 0.0f);
  }
  if (scaleIndex == 0 || v > vessel[i]) {
    vessel[i] = v;
    dir[2 * i] = e.x * v;
    dir[2 * i + 1] = e.y * v;
    scale[i] = (float)scaleIndex;
  }
}
