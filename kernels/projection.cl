// Projection of curve samples with their (t, n, b) frames into one view, and
// the least-squares deprojection of a pair of 2-D displacements (Jackson
// 2016, Eq. 3.16). Twin of shaders/projection.comp and
// engine/cpu/projection.cpp; the model is in strand/projection.hpp.
// entries: project deproject
//
// Arguments as in shaders/projection.comp: the buffers in binding order,
// then the scalars.

// No fused multiply-add contraction: the cpu reference rounds every product.
#pragma OPENCL FP_CONTRACT OFF

#ifndef LOCAL_X
#define LOCAL_X 64
#endif
#ifndef LOCAL_Y
#define LOCAL_Y 1
#endif

inline bool finite1(float v) { return fabs(v) <= 3.0e38f; }  // false for NaN and inf

inline float3 load3(__global const float* a, int i) { return (float3)(a[3 * i], a[3 * i + 1], a[3 * i + 2]); }

inline bool finite3(float3 v) { return finite1(v.x) && finite1(v.y) && finite1(v.z); }

// Pixel and Jacobian rows of world point X in the view at cam; false when
// invalid.
inline bool projectOne(__global const float* cam, float minDepth, float3 X, float2* pix, float3* ju, float3* jv) {
  *pix = (float2)(0.0f, 0.0f);
  *ju = (float3)(0.0f, 0.0f, 0.0f);
  *jv = (float3)(0.0f, 0.0f, 0.0f);
  if (!finite3(X)) return false;
  const float xc = cam[0] * X.x + cam[1] * X.y + cam[2] * X.z + cam[9];
  const float yc = cam[3] * X.x + cam[4] * X.y + cam[5] * X.z + cam[10];
  const float zc = cam[6] * X.x + cam[7] * X.y + cam[8] * X.z + cam[11];
  if (!(zc > minDepth)) return false;
  const float fx = cam[12], fy = cam[13], cx = cam[14], cy = cam[15], skew = cam[16];
  const float k1 = cam[17], k2 = cam[18], p1 = cam[19], p2 = cam[20], k3 = cam[21];
  const float iz = 1.0f / zc;
  const float x = xc * iz, y = yc * iz;
  const float x2 = x * x, y2 = y * y, xy = x * y, r2 = x2 + y2;
  const float radial = 1.0f + r2 * (k1 + r2 * (k2 + r2 * k3));
  const float dradial = k1 + r2 * (2.0f * k2 + 3.0f * k3 * r2);
  const float xd = x * radial + 2.0f * p1 * xy + p2 * (r2 + 2.0f * x2);
  const float yd = y * radial + p1 * (r2 + 2.0f * y2) + 2.0f * p2 * xy;
  *pix = (float2)(fx * xd + skew * yd + cx, fy * yd + cy);
  const float dxx = radial + 2.0f * x2 * dradial + 2.0f * p1 * y + 6.0f * p2 * x;
  const float dxy = 2.0f * xy * dradial + 2.0f * p1 * x + 2.0f * p2 * y;
  const float dyy = radial + 2.0f * y2 * dradial + 6.0f * p1 * y + 2.0f * p2 * x;
  const float a00 = fx * dxx + skew * dxy, a01 = fx * dxy + skew * dyy;
  const float a10 = fy * dxy, a11 = fy * dyy;
  const float cu0 = a00 * iz, cu1 = a01 * iz, cu2 = -(a00 * x + a01 * y) * iz;
  const float cv0 = a10 * iz, cv1 = a11 * iz, cv2 = -(a10 * x + a11 * y) * iz;
  *ju = (float3)(cu0 * cam[0] + cu1 * cam[3] + cu2 * cam[6], cu0 * cam[1] + cu1 * cam[4] + cu2 * cam[7],
                 cu0 * cam[2] + cu1 * cam[5] + cu2 * cam[8]);
  *jv = (float3)(cv0 * cam[0] + cv1 * cam[3] + cv2 * cam[6], cv0 * cam[1] + cv1 * cam[4] + cv2 * cam[7],
                 cv0 * cam[2] + cv1 * cam[5] + cv2 * cam[8]);
  const float2 p = *pix;
  const float3 u = *ju, v = *jv;
  return finite1(p.x + p.y + u.x + u.y + u.z + v.x + v.y + v.z);
}

inline float2 apply(float3 ju, float3 jv, float3 d) {
  return (float2)(ju.x * d.x + ju.y * d.y + ju.z * d.z, jv.x * d.x + jv.y * d.y + jv.z * d.z);
}

inline float dot4(float4 a, float4 b) { return a.x * b.x + a.y * b.y + a.z * b.z + a.w * b.w; }

__kernel __attribute__((reqd_work_group_size(LOCAL_X, LOCAL_Y, 1)))
void projection_project(__global const float* points, __global const float* tangents,
                        __global const float* normals, __global const float* binormals,
                        __global const float* cameras, __global float* pixel, __global float* jacU,
                        __global float* jacV, __global float* tanOut, __global float* norOut,
                        __global float* binOut, __global float* valid, int width, int height, int cameraOffset,
                        float minDepth) {
  const int x = get_global_id(0), y = get_global_id(1);
  if (x >= width || y >= height) return;
  const int i = y * width + x;
  float2 pix;
  float3 ju, jv;
  const float3 t = load3(tangents, i), n = load3(normals, i), b = load3(binormals, i);
  bool ok = projectOne(cameras + cameraOffset, minDepth, load3(points, i), &pix, &ju, &jv) && finite3(t) &&
            finite3(n) && finite3(b);
  float2 jt = (float2)(0.0f, 0.0f), jn = jt, jb = jt;
  if (ok) {
    jt = apply(ju, jv, t);
    jn = apply(ju, jv, n);
    jb = apply(ju, jv, b);
    ok = finite1(jt.x + jt.y + jn.x + jn.y + jb.x + jb.y);
  }
  if (!ok) {
    pix = (float2)(0.0f, 0.0f);
    ju = (float3)(0.0f, 0.0f, 0.0f);
    jv = ju;
    jt = pix;
    jn = pix;
    jb = pix;
  }
  pixel[2 * i] = pix.x;
  pixel[2 * i + 1] = pix.y;
  jacU[3 * i] = ju.x;
  jacU[3 * i + 1] = ju.y;
  jacU[3 * i + 2] = ju.z;
  jacV[3 * i] = jv.x;
  jacV[3 * i + 1] = jv.y;
  jacV[3 * i + 2] = jv.z;
  tanOut[2 * i] = jt.x;
  tanOut[2 * i + 1] = jt.y;
  norOut[2 * i] = jn.x;
  norOut[2 * i + 1] = jn.y;
  binOut[2 * i] = jb.x;
  binOut[2 * i + 1] = jb.y;
  valid[i] = ok ? 1.0f : 0.0f;
}

__kernel __attribute__((reqd_work_group_size(LOCAL_X, LOCAL_Y, 1)))
void projection_deproject(__global const float* points, __global const float* tangents,
                          __global const float* normals, __global const float* binormals,
                          __global const float* leftDisp, __global const float* rightDisp,
                          __global const float* cameras, __global float* displacement,
                          __global float* coefficients, __global float* residual, __global float* valid,
                          int width, int height, float minDepth, float rcond) {
  const int x = get_global_id(0), y = get_global_id(1);
  if (x >= width || y >= height) return;
  const int i = y * width + x;
  const float3 X = load3(points, i);
  const float3 t = load3(tangents, i), n = load3(normals, i), b = load3(binormals, i);
  const float2 dl = (float2)(leftDisp[2 * i], leftDisp[2 * i + 1]);
  const float2 dr = (float2)(rightDisp[2 * i], rightDisp[2 * i + 1]);
  float2 pl, pr;
  float3 lu, lv, ru, rv;
  bool ok = projectOne(cameras, minDepth, X, &pl, &lu, &lv);
  ok = projectOne(cameras + 24, minDepth, X, &pr, &ru, &rv) && ok;
  ok = ok && finite3(t) && finite3(n) && finite3(b) && finite1(dl.x + dl.y + dr.x + dr.y);
  float3 coef = (float3)(0.0f, 0.0f, 0.0f), disp = coef;
  float res = 0.0f;
  if (ok) {
    // Columns of A (Eq. 3.16): [J_l e; J_r e] for e = t, n, b; modified
    // Gram-Schmidt QR, as the cpu reference.
    float4 a1 = (float4)(apply(lu, lv, t), apply(ru, rv, t));
    float4 a2 = (float4)(apply(lu, lv, n), apply(ru, rv, n));
    float4 a3 = (float4)(apply(lu, lv, b), apply(ru, rv, b));
    float4 d = (float4)(dl, dr);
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
      res = sqrt(dot4(d, d));
      coef.z = z3 / r33;
      coef.y = (z2 - r23 * coef.z) / r22;
      coef.x = (z1 - r12 * coef.y - r13 * coef.z) / r11;
      disp = coef.x * t + coef.y * n + coef.z * b;
      ok = finite1(disp.x + disp.y + disp.z + res);
    }
  }
  if (!ok) {
    coef = (float3)(0.0f, 0.0f, 0.0f);
    disp = coef;
    res = 0.0f;
  }
  displacement[3 * i] = disp.x;
  displacement[3 * i + 1] = disp.y;
  displacement[3 * i + 2] = disp.z;
  coefficients[3 * i] = coef.x;
  coefficients[3 * i + 1] = coef.y;
  coefficients[3 * i + 2] = coef.z;
  residual[i] = res;
  valid[i] = ok ? 1.0f : 0.0f;
}
