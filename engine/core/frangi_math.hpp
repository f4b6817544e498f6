// Per-pixel Frangi response and ridge direction of a 2x2 symmetric Hessian.
// shaders/frangi.comp and kernels/frangi.cl implement the same steps in the
// same order, so the three backends agree to rounding.
#pragma once

#include <cmath>

namespace strand {

// 1 - exp(-x) for x >= 0 without the cancellation of the direct form: with
// c = 15 on [0,1] images S^2 / 2c^2 is ~1e-6, where 1 - expf(-x) keeps only
// a couple of digits. The GPU twins use the same split.
inline float oneMinusExpNeg(float x) {
  return x < 1e-3f ? x * (1.0f - x * (0.5f - x * (1.0f / 6.0f))) : 1.0f - std::exp(-x);
}

struct RidgePixel {
  float v = 0.0f;               // vesselness V
  float dirX = 1.0f, dirY = 0.0f;  // unit v1 (along the ridge), x >= 0
  float s = 0.0f;               // S = sqrt(l1^2 + l2^2)
};

// hxx, hxy, hyy are sigma^2-normalised. polaritySign is +1 for bright ridges
// (keep l2 < 0) and -1 for dark ridges (keep l2 > 0).
inline RidgePixel frangiPixel(float hxx, float hxy, float hyy, float beta, float c,
                              float polaritySign) {
  RidgePixel out;
  const float half_tr = 0.5f * (hxx + hyy);
  const float d = 0.5f * (hxx - hyy);
  const float r = std::sqrt(d * d + hxy * hxy);
  const float mu_p = half_tr + r;
  const float mu_m = half_tr - r;
  const bool p_is_l2 = std::fabs(mu_p) >= std::fabs(mu_m);
  const float l2 = p_is_l2 ? mu_p : mu_m;
  const float l1 = p_is_l2 ? mu_m : mu_p;
  const float s2 = l1 * l1 + l2 * l2;
  out.s = std::sqrt(s2);
  if (polaritySign * l2 < 0.0f) {
    const float rb = l1 / l2;
    out.v = std::exp(-(rb * rb) / (2.0f * beta * beta)) * oneMinusExpNeg(s2 / (2.0f * c * c));
  }
  // Eigenvector of l1: (hxy, l1 - hxx) or (l1 - hyy, hxy), the better
  // conditioned one. l1 - hxx = -d -/+ r, l1 - hyy = d -/+ r.
  const float sr = p_is_l2 ? -r : r;  // l1 = half_tr + sr
  const float ax = hxy, ay = -d + sr;
  const float bx = d + sr, by = hxy;
  const float na = ax * ax + ay * ay, nb = bx * bx + by * by;
  float ex = na >= nb ? ax : bx;
  float ey = na >= nb ? ay : by;
  const float n = na >= nb ? na : nb;
  if (n > 1e-30f) {
    const float inv = 1.0f / std::sqrt(n);
    ex *= inv;
    ey *= inv;
    if (ex < 0.0f || (ex == 0.0f && ey < 0.0f)) {
      ex = -ex;
      ey = -ey;
    }
  } else {
    ex = 1.0f;  // isotropic: any direction is an eigenvector
    ey = 0.0f;
  }
  out.dirX = ex;
  out.dirY = ey;
  return out;
}

}  // namespace strand
