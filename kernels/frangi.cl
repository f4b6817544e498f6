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

#define MAX_TILE_RADIUS 64
#define TILE_W 64
#define TILE_H 4
#if LOCAL_X == TILE_W && LOCAL_Y <= TILE_H
#define ROWS_TILED 1
#else
#define ROWS_TILED 0
#endif

__kernel __attribute__((reqd_work_group_size(LOCAL_X, LOCAL_Y, 1)))
void frangi_rows(__global const float* src, __global const float* taps, __global float* rows,
                 int width, int height, int radius, int tapOffset) {
  const int lx = get_local_id(0), ly = get_local_id(1);
  const int x = get_global_id(0), y = get_global_id(1);
  const int r = radius, n = 2 * r + 1;
#if ROWS_TILED
  __local float tile[TILE_H][TILE_W + 2 * MAX_TILE_RADIUS];
  const int x0 = get_group_id(0) * LOCAL_X;
  const bool useTile = r <= MAX_TILE_RADIUS;
  const int yc = min(y, height - 1);
  if (useTile) {
    for (int i = lx; i < LOCAL_X + 2 * r; i += LOCAL_X) {
      tile[ly][i] = src[yc * width + reflect_index(x0 - r + i, width)];
    }
  }
  barrier(CLK_LOCAL_MEM_FENCE);
#else
  const bool useTile = false;
  (void)lx;
  (void)ly;
#endif
  if (x >= width || y >= height) return;
  float a0 = 0.0f, a1 = 0.0f, a2 = 0.0f;
  for (int j = -r; j <= r; ++j) {
#if ROWS_TILED
    const float f = useTile ? tile[ly][lx + r - j] : src[y * width + reflect_index(x - j, width)];
#else
    const float f = src[y * width + reflect_index(x - j, width)];
#endif
    a0 += f * taps[tapOffset + j + r];
    a1 += f * taps[tapOffset + n + j + r];
    a2 += f * taps[tapOffset + 2 * n + j + r];
  }
  const int plane = width * height, i = y * width + x;
  rows[i] = a0;
  rows[plane + i] = a1;
  rows[2 * plane + i] = a2;
  (void)useTile;
}

__kernel __attribute__((reqd_work_group_size(LOCAL_X, LOCAL_Y, 1)))
void frangi_cols(__global const float* rows, __global const float* taps, __global float* hess,
                 __global uint* maxS, int width, int height, int radius, int tapOffset, float sigma2,
                 int scaleIndex, int computeMax) {
  __local uint groupMax;
  const int x = get_global_id(0), y = get_global_id(1);
  const bool inside = x < width && y < height;
  const bool leader = get_local_id(0) == 0 && get_local_id(1) == 0;
  if (leader) groupMax = 0u;
  barrier(CLK_LOCAL_MEM_FENCE);
  const int r = radius, n = 2 * r + 1, plane = width * height;
  float s = 0.0f;
  if (inside) {
    float hxx = 0.0f, hxy = 0.0f, hyy = 0.0f;
    for (int j = -r; j <= r; ++j) {
      const int o = reflect_index(y - j, height) * width + x;
      hxx += rows[2 * plane + o] * taps[tapOffset + j + r];
      hxy += rows[plane + o] * taps[tapOffset + n + j + r];
      hyy += rows[o] * taps[tapOffset + 2 * n + j + r];
    }
    hxx *= sigma2;
    hxy *= sigma2;
    hyy *= sigma2;
    const int i = y * width + x;
    hess[i] = hxx;
    hess[plane + i] = hxy;
    hess[2 * plane + i] = hyy;
    s = sqrt(hxx * hxx + 2.0f * hxy * hxy + hyy * hyy);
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
