#version 450
// Hessian + Frangi vesselness with ridge direction (Jackson 2016, Eq. 3.1).
// Twin of kernels/frangi.cl and engine/cpu/frangi.cpp; the dispatch order
// and argument lists are in engine/gpu/frangi.cpp.
// entries: rows cols response
//
// rows:     src (w*h) -> rows (3 planes: g0, g1, g2 along x), sampled
//           Gaussian-derivative taps, reflect border.
// cols:     rows -> hess (3 planes: Hxx, Hxy, Hyy, times sigma^2); optional
//           max of S = |H|_F into maxS[scale] (float bits, atomicMax).
// response: hess -> V, V' = v1 V, winning scale (max over scales).

layout(local_size_x_id = 0, local_size_y_id = 1) in;

int reflect_index(int i, int n) {
  if (i < 0) i = -i - 1;
  if (i >= n) i = 2 * n - 1 - i;
  return clamp(i, 0, n - 1);
}

#if defined(ENTRY_ROWS)
// Widest kernel radius that the shared-memory tile holds; wider kernels read
// global memory directly.
#define MAX_TILE_RADIUS 64
#define TILE_W 64
#define TILE_H 4
layout(std430, set = 0, binding = 0) readonly buffer Src { float src[]; };
layout(std430, set = 0, binding = 1) readonly buffer Taps { float taps[]; };
layout(std430, set = 0, binding = 2) writeonly buffer Rows { float rows[]; };
layout(push_constant) uniform Params {
  int width;
  int height;
  int radius;
  int tapOffset;
} p;
shared float tile[TILE_H][TILE_W + 2 * MAX_TILE_RADIUS];

void main() {
  const int lx = int(gl_LocalInvocationID.x), ly = int(gl_LocalInvocationID.y);
  const int x = int(gl_GlobalInvocationID.x), y = int(gl_GlobalInvocationID.y);
  const int r = p.radius, n = 2 * r + 1;
  const int x0 = int(gl_WorkGroupID.x) * int(gl_WorkGroupSize.x);
  const bool useTile = r <= MAX_TILE_RADIUS && gl_WorkGroupSize.x == TILE_W && gl_WorkGroupSize.y <= TILE_H;
  const int yc = min(y, p.height - 1);
  if (useTile) {
    for (int i = lx; i < int(gl_WorkGroupSize.x) + 2 * r; i += int(gl_WorkGroupSize.x)) {
      tile[ly][i] = src[yc * p.width + reflect_index(x0 - r + i, p.width)];
    }
  }
  barrier();
  if (x >= p.width || y >= p.height) return;
  float a0 = 0.0, a1 = 0.0, a2 = 0.0;
  for (int j = -r; j <= r; ++j) {
    // f(x - j): tile index (x - j) - (x0 - r) = lx + r - j
    const float f = useTile ? tile[ly][lx + r - j] : src[y * p.width + reflect_index(x - j, p.width)];
    a0 += f * taps[p.tapOffset + j + r];
    a1 += f * taps[p.tapOffset + n + j + r];
    a2 += f * taps[p.tapOffset + 2 * n + j + r];
  }
  const int plane = p.width * p.height, i = y * p.width + x;
  rows[i] = a0;
  rows[plane + i] = a1;
  rows[2 * plane + i] = a2;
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
  const int x = int(gl_GlobalInvocationID.x), y = int(gl_GlobalInvocationID.y);
  const bool inside = x < p.width && y < p.height;
  const bool leader = gl_LocalInvocationIndex == 0u;
  if (leader) groupMax = 0u;
  barrier();
  const int r = p.radius, n = 2 * r + 1, plane = p.width * p.height;
  float s = 0.0;
  if (inside) {
    float hxx = 0.0, hxy = 0.0, hyy = 0.0;
    for (int j = -r; j <= r; ++j) {
      const int o = reflect_index(y - j, p.height) * p.width + x;
      hxx += rows[2 * plane + o] * taps[p.tapOffset + j + r];
      hxy += rows[plane + o] * taps[p.tapOffset + n + j + r];
      hyy += rows[o] * taps[p.tapOffset + 2 * n + j + r];
    }
    hxx *= p.sigma2;
    hxy *= p.sigma2;
    hyy *= p.sigma2;
    const int i = y * p.width + x;
    hess[i] = hxx;
    hess[plane + i] = hxy;
    hess[2 * plane + i] = hyy;
    s = sqrt(hxx * hxx + 2.0 * hxy * hxy + hyy * hyy);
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
// 1 - exp(-x) without cancellation for small x (see frangi_math.hpp).
float one_minus_exp_neg(float x) {
  return x < 1e-3 ? x * (1.0 - x * (0.5 - x * (1.0 / 6.0))) : 1.0 - exp(-x);
}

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
  float c = p.c;
  if (p.cAuto != 0) {
    const float m = uintBitsToFloat(maxS[p.scaleIndex]);
    c = m > 0.0 ? 0.5 * m : 1.0;
  }
  // Same steps as engine/core/frangi_math.hpp.
  const float half_tr = 0.5 * (hxx + hyy);
  const float d = 0.5 * (hxx - hyy);
  const float rr = sqrt(d * d + hxy * hxy);
  const float mu_p = half_tr + rr, mu_m = half_tr - rr;
  const bool p_is_l2 = abs(mu_p) >= abs(mu_m);
  const float l2 = p_is_l2 ? mu_p : mu_m;
  const float l1 = p_is_l2 ? mu_m : mu_p;
  const float s2 = l1 * l1 + l2 * l2;
  float v = 0.0;
  if (p.polaritySign * l2 < 0.0) {
    const float rb = l1 / l2;
    v = exp(-(rb * rb) / (2.0 * p.beta * p.beta)) * one_minus_exp_neg(s2 / (2.0 * c * c));
  }
  const float sr = p_is_l2 ? -rr : rr;
  const vec2 a = vec2(hxy, -d + sr), b = vec2(d + sr, hxy);
  const float na = dot(a, a), nb = dot(b, b);
  vec2 e = na >= nb ? a : b;
  const float nn = max(na, nb);
  if (nn > 1e-30) {
    e *= 1.0 / sqrt(nn);
    if (e.x < 0.0 || (e.x == 0.0 && e.y < 0.0)) e = -e;
  } else {
    e = vec2(1.0, 0.0);
  }
  if (p.scaleIndex == 0 || v > vessel[i]) {
    vessel[i] = v;
    dir[2 * i] = e.x * v;
    dir[2 * i + 1] = e.y * v;
    scale[i] = float(p.scaleIndex);
  }
}
#endif
