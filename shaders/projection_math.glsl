// Per-sample projection and deprojection math shared by
// shaders/projection.comp and kernels/projection.cl (common subset:
// shaders/dialect.glsl). The cpu twin is engine/cpu/projection.cpp.
#ifndef STRAND_PROJECTION_MATH_GLSL
#define STRAND_PROJECTION_MATH_GLSL

#include "dialect.glsl"

// One view of ProjectionParams::packed(): R (row-major) 0..8, t 9..11,
// fx fy cx cy skew 12..16, k1 k2 p1 p2 k3 17..21, padding 22..23.
#define CAMERA_FLOATS 24

INLINE bool finite1(float v) { return fabs(v) <= 3.0e38f; }  // false for NaN and inf

INLINE bool finite3(float3 v) { return finite1(v.x) && finite1(v.y) && finite1(v.z); }

STRUCT(ViewProjection) {
  bool ok;     // false: behind the camera or not finite
  float2 pix;  // pixel
  float3 ju;   // Jacobian rows d(pixel)/dX
  float3 jv;
};

// Pixel and Jacobian rows of world point X in the view cam.
INLINE ViewProjection projectView(float cam[CAMERA_FLOATS], float minDepth, float3 X) {
  ViewProjection r;
  r.ok = false;
  r.pix = FLOAT2(0.0f, 0.0f);
  r.ju = FLOAT3(0.0f, 0.0f, 0.0f);
  r.jv = FLOAT3(0.0f, 0.0f, 0.0f);
  if (!finite3(X)) return r;
  const float xc = cam[0] * X.x + cam[1] * X.y + cam[2] * X.z + cam[9];
  const float yc = cam[3] * X.x + cam[4] * X.y + cam[5] * X.z + cam[10];
  const float zc = cam[6] * X.x + cam[7] * X.y + cam[8] * X.z + cam[11];
  if (!(zc > minDepth)) return r;
  const float fx = cam[12], fy = cam[13], cx = cam[14], cy = cam[15], skew = cam[16];
  const float k1 = cam[17], k2 = cam[18], p1 = cam[19], p2 = cam[20], k3 = cam[21];
  const float iz = 1.0f / zc;
  const float x = xc * iz, y = yc * iz;
  const float x2 = x * x, y2 = y * y, xy = x * y, r2 = x2 + y2;
  const float radial = 1.0f + r2 * (k1 + r2 * (k2 + r2 * k3));
  const float dradial = k1 + r2 * (2.0f * k2 + 3.0f * k3 * r2);
  const float xd = x * radial + 2.0f * p1 * xy + p2 * (r2 + 2.0f * x2);
  const float yd = y * radial + p1 * (r2 + 2.0f * y2) + 2.0f * p2 * xy;
  r.pix = FLOAT2(fx * xd + skew * yd + cx, fy * yd + cy);
  const float dxx = radial + 2.0f * x2 * dradial + 2.0f * p1 * y + 6.0f * p2 * x;
  const float dxy = 2.0f * xy * dradial + 2.0f * p1 * x + 2.0f * p2 * y;
  const float dyy = radial + 2.0f * y2 * dradial + 6.0f * p1 * y + 2.0f * p2 * x;
  const float a00 = fx * dxx + skew * dxy, a01 = fx * dxy + skew * dyy;
  const float a10 = fy * dxy, a11 = fy * dyy;
  const float cu0 = a00 * iz, cu1 = a01 * iz, cu2 = -(a00 * x + a01 * y) * iz;
  const float cv0 = a10 * iz, cv1 = a11 * iz, cv2 = -(a10 * x + a11 * y) * iz;
  r.ju = FLOAT3(cu0 * cam[0] + cu1 * cam[3] + cu2 * cam[6], cu0 * cam[1] + cu1 * cam[4] + cu2 * cam[7],
                cu0 * cam[2] + cu1 * cam[5] + cu2 * cam[8]);
  r.jv = FLOAT3(cv0 * cam[0] + cv1 * cam[3] + cv2 * cam[6], cv0 * cam[1] + cv1 * cam[4] + cv2 * cam[7],
                cv0 * cam[2] + cv1 * cam[5] + cv2 * cam[8]);
  r.ok = finite1(r.pix.x + r.pix.y + r.ju.x + r.ju.y + r.ju.z + r.jv.x + r.jv.y + r.jv.z);
  return r;
}

// The 2-D image of direction d under the Jacobian rows ju, jv.
INLINE float2 apply(float3 ju, float3 jv, float3 d) {
  return FLOAT2(ju.x * d.x + ju.y * d.y + ju.z * d.z, jv.x * d.x + jv.y * d.y + jv.z * d.z);
}

INLINE float dot4(float4 a, float4 b) { return a.x * b.x + a.y * b.y + a.z * b.z + a.w * b.w; }

INLINE float4 stack2(float2 a, float2 b) { return FLOAT4(a.x, a.y, b.x, b.y); }

STRUCT(SampleProjection) {
  bool ok;  // false: invalid sample (the rest is 0)
  float2 pix;
  float3 ju, jv;
  float2 jt, jn, jb;  // images of the frame's t, n, b
};

// Projection of sample X with frame (t, n, b) into the view cam.
INLINE SampleProjection projectSample(float cam[CAMERA_FLOATS], float minDepth, float3 X, float3 t, float3 n,
                                      float3 b) {
  const ViewProjection v = projectView(cam, minDepth, X);
  SampleProjection r;
  r.ok = v.ok && finite3(t) && finite3(n) && finite3(b);
  r.pix = v.pix;
  r.ju = v.ju;
  r.jv = v.jv;
  r.jt = FLOAT2(0.0f, 0.0f);
  r.jn = r.jt;
  r.jb = r.jt;
  if (r.ok) {
    r.jt = apply(v.ju, v.jv, t);
    r.jn = apply(v.ju, v.jv, n);
    r.jb = apply(v.ju, v.jv, b);
    r.ok = finite1(r.jt.x + r.jt.y + r.jn.x + r.jn.y + r.jb.x + r.jb.y);
  }
  if (!r.ok) {
    r.pix = FLOAT2(0.0f, 0.0f);
    r.ju = FLOAT3(0.0f, 0.0f, 0.0f);
    r.jv = r.ju;
    r.jt = r.pix;
    r.jn = r.pix;
    r.jb = r.pix;
  }
  return r;
}

STRUCT(Deprojection) {
  bool ok;      // false: invalid sample or rank-deficient (the rest is 0)
  float3 coef;  // displacement in the (t, n, b) frame
  float3 disp;  // displacement in world coordinates
  float res;    // residual, px
};

// Least-squares 3-D displacement of sample X with frame (t, n, b) from its
// 2-D displacements dl, dr in the views camL, camR (Eq. 3.16).
INLINE Deprojection deprojectSample(float camL[CAMERA_FLOATS], float camR[CAMERA_FLOATS], float minDepth,
                                    float rcond, float3 X, float3 t, float3 n, float3 b, float2 dl,
                                    float2 dr) {
  const ViewProjection l = projectView(camL, minDepth, X);
  const ViewProjection rt = projectView(camR, minDepth, X);
  bool ok = l.ok && rt.ok && finite3(t) && finite3(n) && finite3(b) && finite1(dl.x + dl.y + dr.x + dr.y);
  Deprojection r;
  r.coef = FLOAT3(0.0f, 0.0f, 0.0f);
  r.disp = r.coef;
  r.res = 0.0f;
  if (ok) {
    // Columns of A: [J_l e; J_r e] for e = t, n, b; modified Gram-Schmidt
    // QR, as the cpu reference.
    float4 a1 = stack2(apply(l.ju, l.jv, t), apply(rt.ju, rt.jv, t));
    float4 a2 = stack2(apply(l.ju, l.jv, n), apply(rt.ju, rt.jv, n));
    float4 a3 = stack2(apply(l.ju, l.jv, b), apply(rt.ju, rt.jv, b));
    float4 d = stack2(dl, dr);
    const float scale = sqrt(fmax(dot4(a1, a1), fmax(dot4(a2, a2), dot4(a3, a3))));
    const float tol = rcond * scale;
    const float r11 = sqrt(dot4(a1, a1));
    float r12 = 0.0f, r13 = 0.0f, r22 = 0.0f, r23 = 0.0f, r33 = 0.0f;
    ok = r11 > tol;
    if (ok) {
      a1 /= r11;
      r12 = dot4(a1, a2);
      a2 -= r12 * a1;
      r13 = dot4(a1, a3);
      a3 -= r13 * a1;
      r22 = sqrt(dot4(a2, a2));
      ok = r22 > tol;
    }
    if (ok) {
      a2 /= r22;
      r23 = dot4(a2, a3);
      a3 -= r23 * a2;
      r33 = sqrt(dot4(a3, a3));
      ok = r33 > tol;
    }
    if (ok) {
      a3 /= r33;
      const float z1 = dot4(a1, d);
      d -= z1 * a1;
      const float z2 = dot4(a2, d);
      d -= z2 * a2;
      const float z3 = dot4(a3, d);
      d -= z3 * a3;
      r.res = sqrt(dot4(d, d));
      r.coef.z = z3 / r33;
      r.coef.y = (z2 - r23 * r.coef.z) / r22;
      r.coef.x = (z1 - r12 * r.coef.y - r13 * r.coef.z) / r11;
      r.disp = r.coef.x * t + r.coef.y * n + r.coef.z * b;
      ok = finite1(r.disp.x + r.disp.y + r.disp.z + r.res);
    }
  }
  if (!ok) {
    r.coef = FLOAT3(0.0f, 0.0f, 0.0f);
    r.disp = r.coef;
    r.res = 0.0f;
  }
  r.ok = ok;
  return r;
}

#endif  // STRAND_PROJECTION_MATH_GLSL
