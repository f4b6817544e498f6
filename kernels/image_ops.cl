// Small element-wise image operations on float buffers (OpenCL C 1.2 twin of
// shaders/image_ops.comp).
// entries: affine
//
// image_ops_affine: dst[i] = src[i] * a + b for i < n (intensity mapping:
// gain and offset, e.g. normalising a response to [0, 1]).
//   arguments: src, dst, int n, float a, float b
//   1-D range: global {n, 1}

__kernel void image_ops_affine(__global const float* src, __global float* dst, const int n,
                               const float a, const float b) {
  // Index over the whole 2-D range so any local size works for a 1-D range.
  const size_t i = get_global_id(1) * get_global_size(0) + get_global_id(0);
  if (n <= 0 || i >= (size_t)n) return;
  dst[i] = src[i] * a + b;
}
