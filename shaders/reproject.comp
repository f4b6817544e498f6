#version 450
#extension GL_GOOGLE_include_directive : require
// Disparity -> 3-D points with the 4x4 matrix Q (cv::reprojectImageTo3D).
// Twin of kernels/reproject.cl and engine/cpu/reproject.cpp; the per-pixel
// math is in shaders/reproject_math.glsl.
// entries: xyz
//
// buffers: 0 disparity (width*height), 1 xyz (3 per pixel), 2 valid (1)
// scalars: int width, height; float q00..q33 (row-major), minDisparity
// 2-D dispatch: global {width, height}

layout(local_size_x_id = 0, local_size_y_id = 1) in;

#include "reproject_math.glsl"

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
  const ReprojectedPixel r = reprojectPixel(p.q, float(x), float(y), disparity[i], p.minDisparity);
  xyz[3 * i] = r.xyz.x;
  xyz[3 * i + 1] = r.xyz.y;
  xyz[3 * i + 2] = r.xyz.z;
  valid[i] = r.ok ? 1.0 : 0.0;
}
