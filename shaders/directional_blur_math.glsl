// Per-pixel steps of the directional blur shared by
// shaders/directional_blur.comp and kernels/directional_blur.cl (common
// subset: shaders/dialect.glsl). The cpu twin is engine/core/blur_math.hpp.
#ifndef STRAND_DIRECTIONAL_BLUR_MATH_GLSL
#define STRAND_DIRECTIONAL_BLUR_MATH_GLSL

#include "dialect.glsl"

// Algorithm 1, one neighbour q of weight g: added when it agrees with the
// running sum acc, subtracted otherwise.
INLINE float2 sign_accumulate(float2 acc, float2 q, float g) {
  const float d = acc.x * q.x + acc.y * q.y;
  const float sg = d > 0.0f ? g : -g;
  return acc + sg * q;
}

// Double-angle form weighted by magnitude: |q| (cos 2phi, sin 2phi).
INLINE float2 double_angle(float2 q) {
  const float m2 = q.x * q.x + q.y * q.y;
  if (m2 > 0.0f) {
    const float inv = 1.0f / sqrt(m2);
    return FLOAT2((q.x * q.x - q.y * q.y) * inv, (2.0f * q.x * q.y) * inv);
  }
  return FLOAT2(0.0f, 0.0f);
}

// Back from the double angle: |z| along arg(z)/2, with x >= 0.
INLINE float2 tensor_resolve(float2 z) {
  const float m = sqrt(z.x * z.x + z.y * z.y);
  if (m > 0.0f) {
    const float c2 = z.x / m;
    const float cx = sqrt(fmax(0.0f, 0.5f * (1.0f + c2)));
    const float sy = sqrt(fmax(0.0f, 0.5f * (1.0f - c2)));
    return FLOAT2(m * cx, m * (z.y < 0.0f ? -sy : sy));
  }
  return FLOAT2(0.0f, 0.0f);
}

#endif  // STRAND_DIRECTIONAL_BLUR_MATH_GLSL
