// Disparity -> 3-D points with the 4x4 matrix Q (cv::reprojectImageTo3D).
// Twin of shaders/reproject.comp and engine/cpu/reproject.cpp; the per-pixel
// math is in shaders/reproject_math.glsl.
// entries: xyz
//
// Arguments as in shaders/reproject.comp: disparity, xyz, valid, then
// width, height, the 16 entries of Q (row-major) and minDisparity.

#include "common.clh"
#include "reproject_math.glsl"

KERNEL void reproject_xyz(__global const float* disparity, __global float* xyz, __global float* valid,
                          int width, int height, float q0, float q1, float q2, float q3, float q4, float q5,
                          float q6, float q7, float q8, float q9, float q10, float q11, float q12, float q13,
                          float q14, float q15, float minDisparity) {
  const int x = get_global_id(0), y = get_global_id(1);
  if (x >= width || y >= height) return;
  const int i = y * width + x;
  float q[16] = {q0, q1, q2, q3, q4, q5, q6, q7, q8, q9, q10, q11, q12, q13, q14, q15};
  const ReprojectedPixel r = reprojectPixel(q, (float)x, (float)y, disparity[i], minDisparity);
  xyz[3 * i] = r.xyz.x;
  xyz[3 * i + 1] = r.xyz.y;
  xyz[3 * i + 2] = r.xyz.z;
  valid[i] = r.ok ? 1.0f : 0.0f;
}
