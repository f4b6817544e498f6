// Directional blur of V' (Jackson 2016, Algorithm 1) and the orientation-
// tensor mode. Twin of shaders/directional_blur.comp (which explains the
// PIX-pixel register sliding) and engine/cpu/directional_blur.cpp;
// per-pixel steps in shaders/directional_blur_math.glsl.
// entries: sign tensor

#include "common.clh"
#include "directional_blur_math.glsl"

#define PIX 4

inline float2 fetch(__global const float* src, int width, int height, int x, int y) {
  const int i = clamp(y, 0, height - 1) * width + clamp(x, 0, width - 1);
  return (float2)(src[2 * i], src[2 * i + 1]);
}

KERNEL void directional_blur_sign(__global const float* src, __global const float* window,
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
        for (int o = 0; o < PIX; ++o) acc[o] = sign_accumulate(acc[o], q[o], g);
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

KERNEL void directional_blur_tensor(__global const float* src, __global const float* window,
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
    const float2 out = tensor_resolve(acc[o]);
    const int i = y * width + x0 + o;
    dst[2 * i] = out.x;
    dst[2 * i + 1] = out.y;
  }
}
