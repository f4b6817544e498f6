#version 450
// Disparity -> 3-D points with the 4x4 matrix Q (cv::reprojectImageTo3D).
// Twin of kernels/reproject.cl and engine/cpu/reproject.cpp.
// entries: xyz
//
// buffers: 0 disparity (width*height), 1 xyz (3 per pixel), 2 valid (1)
// scalars: int width, height; float q00..q33 (row-major), minDisparity
// 2-D dispatch: global {width, height}

layout(local_size_x_id = 0, local_size_y_id = 1) in;

layout(std430, set = 0, binding = 0) readonly buffer Disparity { float disparity[]; };
layout(std430, set = 0, binding = 1) writeonly buffer Xyz { float xyz[]; };
layout(std430, set = 0, binding = 2) writeonly buffer Valid { float valid[]; };
layout(push_constant, std430) uniform Params {
  int width;
  int height;
  float q[16];
  float minDisparity;
} p;

void main() {
  const int x = int(gl_GlobalInvocationID.x), y = int(gl_GlobalInvocationID.y);
  if (x >= p.width || y >= p.height) return;
  const int i = y * p.width + x;
  const float d = disparity[i], fx = float(x), fy = float(y);
  vec3 o = vec3(0.0);
  // A comparison is false for NaN: non-finite disparities are missing.
  bool ok = abs(d) <= 3.0e38 && d >= p.minDisparity;
  if (ok) {
    const float hw = p.q[12] * fx + p.q[13] * fy + p.q[14] * d + p.q[15];
    ok = hw != 0.0;
    if (ok) {
      const float iw = 1.0 / hw;
      o = vec3((p.q[0] * fx + p.q[1] * fy + p.q[2] * d + p.q[3]) * iw,
               (p.q[4] * fx + p.q[5] * fy + p.q[6] * d + p.q[7]) * iw,
               (p.q[8] * fx + p.q[9] * fy + p.q[10] * d + p.q[11]) * iw);
      ok = abs(o.x + o.y + o.z) <= 3.0e38;
    }
  }
  if (!ok) o = vec3(0.0);
  xyz[3 * i] = o.x;
  xyz[3 * i + 1] = o.y;
  xyz[3 * i + 2] = o.z;
  valid[i] = ok ? 1.0 : 0.0;
}
