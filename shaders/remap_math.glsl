// Per-pixel math of the bilinear remap shared by shaders/remap.comp and
// kernels/remap.cl (common subset: shaders/dialect.glsl). The cpu twin is
// engine/cpu/remap.cpp.
#ifndef STRAND_REMAP_MATH_GLSL
#define STRAND_REMAP_MATH_GLSL

#include "dialect.glsl"

// (1 - ay) ((1 - ax) a + ax b) + ay ((1 - ax) c + ax d); a, b: the top row.
INLINE float bilinearMix(float ax, float ay, float a, float b, float c, float d) {
  const float top = (1.0f - ax) * a + ax * b;
  const float bottom = (1.0f - ax) * c + ax * d;
  return (1.0f - ay) * top + ay * bottom;
}

#endif  // STRAND_REMAP_MATH_GLSL
