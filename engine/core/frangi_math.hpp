// Per-pixel Frangi response and ridge direction of a 2x2 symmetric Hessian.
// shaders/frangi_math.glsl (used by both GPU programs) implements the same
// steps in the same order, so the three backends agree to rounding. The cpu form is
// branch-free (selects only) and uses a polynomial exp, so that GCC
// vectorises the per-pixel loop; the GPU twins use their native exp.
#pragma once

#include <cmath>
#include <cstdint>
#include <cstring>

namespace strand {

// e^x for x in [-87, 88] (clamped outside), within ~1 ulp: Cody-Waite range
// reduction x = n ln2 + r and Cephes' degree-6 polynomial for e^r. No calls,
// no branches, so loops over it vectorise (std::exp does not).
inline float expPoly(float x) {
  x = x < -87.0f ? -87.0f : (x > 88.0f ? 88.0f : x);
  // Round x / ln2 to nearest with the 1.5 * 2^23 trick (round-to-nearest mode).
  const float shifted = x * 1.44269504088896341f + 12582912.0f;
  const float n = shifted - 12582912.0f;
  const float r = (x - n * 0.693359375f) - n * -2.12194440e-4f;
  float p = 1.9875691500e-4f;
  p = p * r + 1.3981999507e-3f;
  p = p * r + 8.3334519073e-3f;
  p = p * r + 4.1665795894e-2f;
  p = p * r + 1.6666665459e-1f;
  p = p * r + 5.0000001201e-1f;
  const float er = p * r * r + r + 1.0f;
  const std::int32_t bits = (static_cast<std::int32_t>(n) + 127) << 23;
  float scale;
  std::memcpy(&scale, &bits, sizeof scale);
  return er * scale;
}

// 1 - exp(-x) for x >= 0 without the cancellation of the direct form: with
// c = 15 on [0,1] images S^2 / 2c^2 is ~1e-6, where 1 - expf(-x) keeps only
// a couple of digits. The GPU twins use the same split.
inline float oneMinusExpNeg(float x) {
  const float series = x * (1.0f - x * (0.5f - x * (1.0f / 6.0f)));
  const float direct = 1.0f - expPoly(-x);
  return x < 1e-3f ? series : direct;
}

struct RidgePixel {
  float v = 0.0f;                  // vesselness V
  float dirX = 1.0f, dirY = 0.0f;  // unit v1 (along the ridge), x >= 0
  float s = 0.0f;                  // S = sqrt(l1^2 + l2^2)
};

// hxx, hxy, hyy are sigma^2-normalised. polaritySign is +1 for bright ridges
// (keep l2 < 0) and -1 for dark ridges (keep l2 > 0).
inline RidgePixel frangiPixel(float hxx, float hxy, float hyy, float beta, float c, float polaritySign) {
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
  const bool keep = polaritySign * l2 < 0.0f;  // implies l2 != 0
  const float rb = l1 / (keep ? l2 : 1.0f);
  const float v = expPoly(-(rb * rb) / (2.0f * beta * beta)) * oneMinusExpNeg(s2 / (2.0f * c * c));
  out.v = keep ? v : 0.0f;
  // Eigenvector of l1: (hxy, l1 - hxx) or (l1 - hyy, hxy), the better
  // conditioned one. l1 - hxx = -d -/+ r, l1 - hyy = d -/+ r.
  const float sr = p_is_l2 ? -r : r;  // l1 = half_tr + sr
  const float ax = hxy, ay = -d + sr;
  const float bx = d + sr, by = hxy;
  const float na = ax * ax + ay * ay, nb = bx * bx + by * by;
  const bool useA = na >= nb;
  const float n = useA ? na : nb;
  const bool defined = n > 1e-30f;
  const float inv = 1.0f / std::sqrt(defined ? n : 1.0f);
  float ex = (useA ? ax : bx) * inv;
  float ey = (useA ? ay : by) * inv;
  const bool flip = (ex < 0.0f) | ((ex == 0.0f) & (ey < 0.0f));  // no short-circuit: no branch
  ex = flip ? -ex : ex;
  ey = flip ? -ey : ey;
  // Isotropic Hessian: any direction is an eigenvector.
  out.dirX = defined ? ex : 1.0f;
  out.dirY = defined ? ey : 0.0f;
  return out;
}

}  // namespace strand
