// Per-pixel math of the Brox flow passes shared by shaders/optical_flow.comp
// and kernels/optical_flow.cl (common subset: shaders/dialect.glsl). The cpu
// twin, with the same arithmetic in the same order, is
// engine/cpu/optical_flow.cpp.
#ifndef STRAND_OPTICAL_FLOW_MATH_GLSL
#define STRAND_OPTICAL_FLOW_MATH_GLSL

#include "dialect.glsl"

// mirror 0 clamps to the edge pixel, 1 reflects about it.
INLINE int borderIndex(int i, int n, int mirror) {
  if (mirror != 0) {
    if (i < 0) i = -i;
    if (i >= n) i = 2 * (n - 1) - i;
  }
  return clamp(i, 0, n - 1);
}

// Bilinear taps of a point inside [0,w-1]x[0,h-1]: corner indices and weights.
STRUCT(Tap) {
  int i00, i01, i10, i11;
  float fx, fy;
};

INLINE Tap bilinearTap(int w, int h, float x, float y) {
  const int x0 = TO_INT(floor(x)), y0 = TO_INT(floor(y));
  const int x1 = min(x0 + 1, w - 1), y1 = min(y0 + 1, h - 1);
  Tap t;
  t.i00 = y0 * w + x0;
  t.i01 = y0 * w + x1;
  t.i10 = y1 * w + x0;
  t.i11 = y1 * w + x1;
  t.fx = x - TO_FLOAT(x0);
  t.fy = y - TO_FLOAT(y0);
  return t;
}

// (1 - fy) ((1 - fx) a + fx b) + fy ((1 - fx) c + fx d), as the cpu.
INLINE float lerp2(Tap t, float a, float b, float c, float d) {
  const float top = (1.0f - t.fx) * a + t.fx * b;
  const float bottom = (1.0f - t.fx) * c + t.fx * d;
  return (1.0f - t.fy) * top + t.fy * bottom;
}

// Source coordinate of pixel i's centre at scale (source / destination
// size), clamped to the n source pixels.
INLINE float resampleCoord(int i, float scale, int n) {
  return clamp((TO_FLOAT(i) + 0.5f) * scale - 0.5f, 0.0f, TO_FLOAT(n - 1));
}

// 5-point first derivative from the values at -2, -1, +1, +2.
INLINE float stencil5(float m2, float m1, float p1, float p2) {
  return (m2 - 8.0f * m1 + 8.0f * p1 - p2) * (1.0f / 12.0f);
}

// The data part of the 2x2 system (coef planes D1, D2, A12, B1, B2) at the
// increment (du, dv), from the warp terms and Psi' of the data term.
STRUCT(DataTerm) {
  float d1, d2, a12, b1, b2;
};

INLINE DataTerm robustData(float iz, float ix, float iy, float ixx, float ixy, float iyy, float ixz,
                           float iyz, float du, float dv, float gamma, float eps2) {
  const float dz = iz + ix * du + iy * dv;
  const float dxz = ixz + ixx * du + ixy * dv;
  const float dyz = iyz + ixy * du + iyy * dv;
  const float psiD = 1.0f / sqrt(dz * dz + gamma * (dxz * dxz + dyz * dyz) + eps2);
  const float g = gamma * psiD;
  DataTerm r;
  r.d1 = psiD * ix * ix + g * (ixx * ixx + ixy * ixy);
  r.d2 = psiD * iy * iy + g * (ixy * ixy + iyy * iyy);
  r.a12 = psiD * ix * iy + g * (ixx * ixy + ixy * iyy);
  r.b1 = -(psiD * ix * iz + g * (ixx * ixz + ixy * iyz));
  r.b2 = -(psiD * iy * iz + g * (ixy * ixz + iyy * iyz));
  return r;
}

// Psi' of the smoothness term from the flow's central differences.
INLINE float psiSmooth(float ux, float uy, float vx, float vy, float eps2) {
  return 1.0f / sqrt(ux * ux + uy * uy + vx * vx + vy * vy + eps2);
}

// Weight of the edge between two pixels: alpha (psi_i + psi_j) / 2.
INLINE float edgeWeight(float alpha, float psiA, float psiB) {
  return alpha * (0.5f * (psiA + psiB));
}

// Over-relaxed Gauss-Seidel update of one unknown.
INLINE float sorRelax(float old, float omega, float rhs, float invDiag) {
  return (1.0f - omega) * old + omega * (rhs * invDiag);
}

#endif  // STRAND_OPTICAL_FLOW_MATH_GLSL
