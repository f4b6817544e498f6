// Disparity -> 3-D points with the 4x4 matrix Q (cv::reprojectImageTo3D).
// Twin of shaders/reproject.comp and engine/cpu/reproject.cpp.
// entries: xyz
//
// Arguments as in shaders/reproject.comp: disparity, xyz, valid, then
// width, height, the 16 entries of Q (row-major) and minDisparity.

// No fused multiply-add contraction: the cpu reference rounds every product.
#pragma OPENCL FP_CONTRACT OFF

#ifndef LOCAL_X
#define LOCAL_X 16
#endif
#ifndef LOCAL_Y
#define LOCAL_Y 16
#endif

__kernel __attribute__((reqd_work_group_size(LOCAL_X, LOCAL_Y, 1)))
void reproject_xyz(__global const float* disparity, __global float* xyz, __global float* valid, int width,
                   int height, float q0, float q1, float q2, float q3, float q4, float q5, float q6, float q7,
                   float q8, float q9, float q10, float q11, float q12, float q13, float q14, float q15,
                   float minDisparity) {
  const int x = get_global_id(0), y = get_global_id(1);
  if (x >= width || y >= height) return;
  const int i = y * width + x;
  const float d = disparity[i], fx = (float)x, fy = (float)y;
  float3 o = (float3)(0.0f, 0.0f, 0.0f);
  // A comparison is false for NaN: non-finite disparities are missing.
  bool ok = fabs(d) <= 3.0e38f && d >= minDisparity;
  if (ok) {
    const float hw = q12 * fx + q13 * fy + q14 * d + q15;
    ok = hw != 0.0f;
    if (ok) {
      const float iw = 1.0f / hw;
      o = (float3)((q0 * fx + q1 * fy + q2 * d + q3) * iw, (q4 * fx + q5 * fy + q6 * d + q7) * iw,
                   (q8 * fx + q9 * fy + q10 * d + q11) * iw);
      ok = fabs(o.x + o.y + o.z) <= 3.0e38f;
    }
  }
  if (!ok) o = (float3)(0.0f, 0.0f, 0.0f);
  xyz[3 * i] = o.x;
  xyz[3 * i + 1] = o.y;
  xyz[3 * i + 2] = o.z;
  valid[i] = ok ? 1.0f : 0.0f;
}
