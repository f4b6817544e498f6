// Small element-wise image operations on float buffers.
// entries: affine
//
// affine: dst[i] = src[i] * a + b for i < n (intensity mapping: gain and
// offset, e.g. normalising a response to [0, 1]).
//   buffers: 0 src (float), 1 dst (float)
//   scalars: int n, float a, float b
//   1-D dispatch: global {n, 1}
#version 450

layout(local_size_x_id = 0, local_size_y_id = 1) in;

#if defined(ENTRY_AFFINE)
layout(push_constant) uniform Params {
  int n;
  float a;
  float b;
} p;

layout(std430, set = 0, binding = 0) readonly buffer Src { float data[]; } src;
layout(std430, set = 0, binding = 1) writeonly buffer Dst { float data[]; } dst;

void main() {
  // Index over the whole 2-D grid so any local size works for a 1-D range.
  const uint i = gl_GlobalInvocationID.y * (gl_NumWorkGroups.x * gl_WorkGroupSize.x) +
                 gl_GlobalInvocationID.x;
  if (p.n <= 0 || i >= uint(p.n)) return;
  dst.data[i] = src.data[i] * p.a + p.b;
}
#endif
