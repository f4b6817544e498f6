// Directional blur of V' (Jackson 2016, Algorithm 1) and the orientation-
// tensor mode. Twin of shaders/directional_blur.comp (which explains the
// PIX-pixel register sliding) and engine/cpu/directional_blur.cpp.
// entries: sign tensor

// No fused multiply-add contraction: the cpu reference rounds every product.
#pragma OPENCL FP_CONTRACT OFF

#ifndef LOCAL_X
#define LOCAL_X 16
#endif
#ifndef LOCAL_Y
#define LOCAL_Y 16
#endif

#define PIX 4

inline float2 fetch(__global const float* src, int width, int height, int x, int y) {
  const int i = clamp(y, 0, height - 1) * width + clamp(x, 0, width - 1);
  return (float2)(src[2 * i], src[2 * i + 1]);
}

// Double-angle form weighted by magnitude: |q| (cos 2phi, sin 2phi).
inline float2 double_angle(float2 q) {
  const float m2 = q.x * q.x + q.y * q.y;
  if (m2 > 0.0f) {
    const float inv = 1.0f / sqrt(m2);
    return (float2)((q.x * q.x - q.y * q.y) * inv, (2.0f * q.x * q.y) * inv);
  }
  return (float2)(0.0f, 0.0f);
}

__kernel __attribute__((reqd_work_group_size(LOCAL_X, LOCAL_Y, 1)))
void directional_blur_sign(__global const float* src, __global const float* window,
                           __global float* dst, int width, int height, int radius) {
  const int x0 = get_global_id(0) * PIX, y = get_global_id(1);
  if (x0 >= width || y >= height) return;
  const int r = radius, n = 2 * r + 1;
  float2 acc[PIX];
  for (int o = 0; o < PIX; ++o) acc[o] = window[r * n + r] * fetch(src, width, height, x0 + o, y);
  for (int s = -r; s <= r; ++s) {
    float2 q[PIX];
    for (int o = 0; o < PIX; ++o) q[o] = fetch(src, width, height, x0 + o - r, y + s);
    for (int l = -r; l <= r; ++l) {
      const float g = window[(s + r) * n + (l + r)];
      if (l != 0 || s != 0) {
        for (int o = 0; o < PIX; ++o) {
          const float d = acc[o].x * q[o].x + acc[o].y * q[o].y;
          const float sg = d > 0.0f ? g : -g;
          acc[o] += sg * q[o];
        }
      }
      for (int o = 0; o < PIX - 1; ++o) q[o] = q[o + 1];
      q[PIX - 1] = fetch(src, width, height, x0 + PIX + l, y + s);
    }
  }
  for (int o = 0; o < PIX; ++o) {
    if (x0 + o >= width) break;
    const int i = y * width + x0 + o;
    dst[2 * i] = acc[o].x;
    dst[2 * i + 1] = acc[o].y;
  }
}

__kernel __attribute__((reqd_work_group_size(LOCAL_X, LOCAL_Y, 1)))
void directional_blur_tensor(__global const float* src, __global const float* window,
                             __global float* dst, int width, int height, int radius) {
  const int x0 = get_global_id(0) * PIX, y = get_global_id(1);
  if (x0 >= width || y >= height) return;
  const int r = radius, n = 2 * r + 1;
  float2 acc[PIX];
  for (int o = 0; o < PIX; ++o) acc[o] = (float2)(0.0f, 0.0f);
  for (int s = -r; s <= r; ++s) {
    float2 q[PIX];
    for (int o = 0; o < PIX; ++o) q[o] = double_angle(fetch(src, width, height, x0 + o - r, y + s));
    for (int l = -r; l <= r; ++l) {
      const float g = window[(s + r) * n + (l + r)];
      for (int o = 0; o < PIX; ++o) acc[o] += g * q[o];
      for (int o = 0; o < PIX - 1; ++o) q[o] = q[o + 1];
      q[PIX - 1] = double_angle(fetch(src, width, height, x0 + PIX + l, y + s));
    }
  }
  for (int o = 0; o < PIX; ++o) {
    if (x0 + o >= width) break;
    const float2 z = acc[o];
    const float m = sqrt(z.x * z.x + z.y * z.y);
    float2 out = (float2)(0.0f, 0.0f);
    if (m > 0.0f) {
      const float c2 = z.x / m;
      const float cx = sqrt(fmax(0.0f, 0.5f * (1.0f + c2)));
      const float sy = sqrt(fmax(0.0f, 0.5f * (1.0f - c2)));
      out = (float2)(m * cx, m * (z.y < 0.0f ? -sy : sy));
    }
    const int i = y * width + x0 + o;
    dst[2 * i] = out.x;
    dst[2 * i + 1] = out.y;
  }
}
