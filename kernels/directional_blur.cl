// Directional blur of V' (Jackson 2016, Algorithm 1) and the orientation-
// tensor mode. Twin of shaders/directional_blur.comp and
// engine/cpu/directional_blur.cpp.
// entries: sign tensor

// No fused multiply-add contraction: the cpu reference rounds every product.
#pragma OPENCL FP_CONTRACT OFF

#ifndef LOCAL_X
#define LOCAL_X 16
#endif
#ifndef LOCAL_Y
#define LOCAL_Y 16
#endif

inline float2 fetch(__global const float* src, int width, int height, int x, int y) {
  const int i = clamp(y, 0, height - 1) * width + clamp(x, 0, width - 1);
  return (float2)(src[2 * i], src[2 * i + 1]);
}

__kernel __attribute__((reqd_work_group_size(LOCAL_X, LOCAL_Y, 1)))
void directional_blur_sign(__global const float* src, __global const float* window,
                           __global float* dst, int width, int height, int radius) {
  const int x = get_global_id(0), y = get_global_id(1);
  if (x >= width || y >= height) return;
  const int r = radius, n = 2 * r + 1;
  // Fixed visiting order: centre first, then raster order.
  float2 v = window[r * n + r] * fetch(src, width, height, x, y);
  for (int s = -r; s <= r; ++s) {
    for (int l = -r; l <= r; ++l) {
      if (l == 0 && s == 0) continue;
      const float g = window[(s + r) * n + (l + r)];
      const float2 q = fetch(src, width, height, x + l, y + s);
      const float d = v.x * q.x + v.y * q.y;
      if (d > 0.0f) {
        v += g * q;
      } else {
        v -= g * q;
      }
    }
  }
  const int i = y * width + x;
  dst[2 * i] = v.x;
  dst[2 * i + 1] = v.y;
}

__kernel __attribute__((reqd_work_group_size(LOCAL_X, LOCAL_Y, 1)))
void directional_blur_tensor(__global const float* src, __global const float* window,
                             __global float* dst, int width, int height, int radius) {
  const int x = get_global_id(0), y = get_global_id(1);
  if (x >= width || y >= height) return;
  const int r = radius, n = 2 * r + 1;
  float2 z = (float2)(0.0f, 0.0f);
  for (int s = -r; s <= r; ++s) {
    for (int l = -r; l <= r; ++l) {
      const float g = window[(s + r) * n + (l + r)];
      const float2 q = fetch(src, width, height, x + l, y + s);
      const float m2 = q.x * q.x + q.y * q.y;
      if (m2 > 0.0f) {
        const float inv = 1.0f / sqrt(m2);
        z.x += g * (q.x * q.x - q.y * q.y) * inv;
        z.y += g * (2.0f * q.x * q.y) * inv;
      }
    }
  }
  const float m = sqrt(z.x * z.x + z.y * z.y);
  float2 o = (float2)(0.0f, 0.0f);
  if (m > 0.0f) {
    const float c2 = z.x / m;
    const float cx = sqrt(fmax(0.0f, 0.5f * (1.0f + c2)));
    const float sy = sqrt(fmax(0.0f, 0.5f * (1.0f - c2)));
    o = (float2)(m * cx, m * (z.y < 0.0f ? -sy : sy));
  }
  const int i = y * width + x;
  dst[2 * i] = o.x;
  dst[2 * i + 1] = o.y;
}
