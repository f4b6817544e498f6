// Projection of curve samples with their (t, n, b) frames into one view, and
// the least-squares deprojection of a pair of 2-D displacements (Jackson
// 2016, Eq. 3.16). Twin of shaders/projection.comp and
// engine/cpu/projection.cpp; the model is in strand/projection.hpp. The
// per-sample math is in shaders/projection_math.glsl.
// entries: project deproject
//
// Arguments as in shaders/projection.comp: the buffers in binding order,
// then the scalars.

// Default for compiling by hand: the dispatch's 64x1 groups.
#ifndef LOCAL_X
#define LOCAL_X 64
#define LOCAL_Y 1
#endif
#include "common.clh"
#include "projection_math.glsl"

inline float3 load3(__global const float* a, int i) { return (float3)(a[3 * i], a[3 * i + 1], a[3 * i + 2]); }

inline void loadCamera(__global const float* cameras, float c[CAMERA_FLOATS]) {
  for (int k = 0; k < CAMERA_FLOATS; ++k) c[k] = cameras[k];
}

KERNEL void projection_project(__global const float* points, __global const float* tangents,
                               __global const float* normals, __global const float* binormals,
                               __global const float* cameras, __global float* pixel, __global float* jacU,
                               __global float* jacV, __global float* tanOut, __global float* norOut,
                               __global float* binOut, __global float* valid, int width, int height,
                               int cameraOffset, float minDepth) {
  const int x = get_global_id(0), y = get_global_id(1);
  if (x >= width || y >= height) return;
  const int i = y * width + x;
  const float3 t = load3(tangents, i), n = load3(normals, i), b = load3(binormals, i);
  float c[CAMERA_FLOATS];
  loadCamera(cameras + cameraOffset, c);
  const SampleProjection r = projectSample(c, minDepth, load3(points, i), t, n, b);
  pixel[2 * i] = r.pix.x;
  pixel[2 * i + 1] = r.pix.y;
  jacU[3 * i] = r.ju.x;
  jacU[3 * i + 1] = r.ju.y;
  jacU[3 * i + 2] = r.ju.z;
  jacV[3 * i] = r.jv.x;
  jacV[3 * i + 1] = r.jv.y;
  jacV[3 * i + 2] = r.jv.z;
  tanOut[2 * i] = r.jt.x;
  tanOut[2 * i + 1] = r.jt.y;
  norOut[2 * i] = r.jn.x;
  norOut[2 * i + 1] = r.jn.y;
  binOut[2 * i] = r.jb.x;
  binOut[2 * i + 1] = r.jb.y;
  valid[i] = r.ok ? 1.0f : 0.0f;
}

KERNEL void projection_deproject(__global const float* points, __global const float* tangents,
                                 __global const float* normals, __global const float* binormals,
                                 __global const float* leftDisp, __global const float* rightDisp,
                                 __global const float* cameras, __global float* displacement,
                                 __global float* coefficients, __global float* residual,
                                 __global float* valid, int width, int height, float minDepth, float rcond) {
  const int x = get_global_id(0), y = get_global_id(1);
  if (x >= width || y >= height) return;
  const int i = y * width + x;
  const float3 X = load3(points, i);
  const float3 t = load3(tangents, i), n = load3(normals, i), b = load3(binormals, i);
  const float2 dl = (float2)(leftDisp[2 * i], leftDisp[2 * i + 1]);
  const float2 dr = (float2)(rightDisp[2 * i], rightDisp[2 * i + 1]);
  float cl[CAMERA_FLOATS], cr[CAMERA_FLOATS];
  loadCamera(cameras, cl);
  loadCamera(cameras + CAMERA_FLOATS, cr);
  const Deprojection r = deprojectSample(cl, cr, minDepth, rcond, X, t, n, b, dl, dr);
  displacement[3 * i] = r.disp.x;
  displacement[3 * i + 1] = r.disp.y;
  displacement[3 * i + 2] = r.disp.z;
  coefficients[3 * i] = r.coef.x;
  coefficients[3 * i + 1] = r.coef.y;
  coefficients[3 * i + 2] = r.coef.z;
  residual[i] = r.res;
  valid[i] = r.ok ? 1.0f : 0.0f;
}
