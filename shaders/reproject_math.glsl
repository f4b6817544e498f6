// Per-pixel math of the disparity reprojection shared by
// shaders/reproject.comp and kernels/reproject.cl (common subset:
// shaders/dialect.glsl). The cpu twin is engine/cpu/reproject.cpp.
#ifndef STRAND_REPROJECT_MATH_GLSL
#define STRAND_REPROJECT_MATH_GLSL

#include "dialect.glsl"

STRUCT(ReprojectedPixel) {
  bool ok;     // false: missing disparity or point at infinity (xyz is 0)
  float3 xyz;
};

// Q (x, y, d, 1) dehomogenised, for Q row-major.
INLINE ReprojectedPixel reprojectPixel(float q[16], float fx, float fy, float d, float minDisparity) {
  ReprojectedPixel r;
  r.xyz = FLOAT3(0.0f, 0.0f, 0.0f);
  // A comparison is false for NaN: non-finite disparities are missing.
  bool ok = fabs(d) <= 3.0e38f && d >= minDisparity;
  if (ok) {
    const float hw = q[12] * fx + q[13] * fy + q[14] * d + q[15];
    ok = hw != 0.0f;
    if (ok) {
      const float iw = 1.0f / hw;
      r.xyz = FLOAT3((q[0] * fx + q[1] * fy + q[2] * d + q[3]) * iw,
                     (q[4] * fx + q[5] * fy + q[6] * d + q[7]) * iw,
                     (q[8] * fx + q[9] * fy + q[10] * d + q[11]) * iw);
      ok = fabs(r.xyz.x + r.xyz.y + r.xyz.z) <= 3.0e38f;
    }
  }
  if (!ok) r.xyz = FLOAT3(0.0f, 0.0f, 0.0f);
  r.ok = ok;
  return r;
}

#endif  // STRAND_REPROJECT_MATH_GLSL
