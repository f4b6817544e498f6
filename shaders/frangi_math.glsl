// Per-pixel Frangi math shared by shaders/frangi.comp and kernels/frangi.cl
// (common subset: shaders/dialect.glsl). The cpu twin, with the same steps
// in the same order, is engine/core/frangi_math.hpp.
#ifndef STRAND_FRANGI_MATH_GLSL
#define STRAND_FRANGI_MATH_GLSL

#include "dialect.glsl"

// Reflect border (abcd|dcba); clamped for images narrower than the radius.
INLINE int reflect_index(int i, int n) {
  if (i < 0) i = -i - 1;
  if (i >= n) i = 2 * n - 1 - i;
  return clamp(i, 0, n - 1);
}

// S = |H|_F of the sigma^2-normalised Hessian.
INLINE float hessian_norm(float hxx, float hxy, float hyy) {
  return sqrt(hxx * hxx + 2.0f * hxy * hxy + hyy * hyy);
}

// c = S_max / 2 (1 for a flat image), from the max of S over the image.
INLINE float frangi_auto_c(float maxS) {
  return maxS > 0.0f ? 0.5f * maxS : 1.0f;
}

// 1 - exp(-x) without cancellation for small x (see frangi_math.hpp).
INLINE float one_minus_exp_neg(float x) {
  return x < 1e-3f ? x * (1.0f - x * (0.5f - x * (1.0f / 6.0f))) : 1.0f - exp(-x);
}

STRUCT(FrangiPixel) {
  float v;     // vesselness V
  float2 dir;  // unit eigenvector of l1 (along the ridge), x >= 0
};

// Vesselness and ridge direction of a sigma^2-normalised Hessian;
// polaritySign +1 keeps bright ridges (l2 < 0), -1 dark ones.
INLINE FrangiPixel frangi_pixel(float hxx, float hxy, float hyy, float beta, float c, float polaritySign) {
  const float half_tr = 0.5f * (hxx + hyy);
  const float d = 0.5f * (hxx - hyy);
  const float rr = sqrt(d * d + hxy * hxy);
  const float mu_p = half_tr + rr, mu_m = half_tr - rr;
  const bool p_is_l2 = fabs(mu_p) >= fabs(mu_m);
  const float l2 = p_is_l2 ? mu_p : mu_m;
  const float l1 = p_is_l2 ? mu_m : mu_p;
  const float s2 = l1 * l1 + l2 * l2;
  FrangiPixel px;
  px.v = 0.0f;
  if (polaritySign * l2 < 0.0f) {
    const float rb = l1 / l2;
    px.v = exp(-(rb * rb) / (2.0f * beta * beta)) * one_minus_exp_neg(s2 / (2.0f * c * c));
  }
  // Eigenvector of l1 = half_tr + sr: the better conditioned of two forms.
  const float sr = p_is_l2 ? -rr : rr;
  const float2 a = FLOAT2(hxy, -d + sr), b = FLOAT2(d + sr, hxy);
  const float na = dot(a, a), nb = dot(b, b);
  float2 e = na >= nb ? a : b;
  const float nn = fmax(na, nb);
  if (nn > 1e-30f) {
    e *= 1.0f / sqrt(nn);
    if (e.x < 0.0f || (e.x == 0.0f && e.y < 0.0f)) e = -e;
  } else {
    e = FLOAT2(1.0f, 0.0f);  // isotropic: any direction
  }
  px.dir = e;
  return px;
}

#endif  // STRAND_FRANGI_MATH_GLSL
