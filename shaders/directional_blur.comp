#version 450
#extension GL_GOOGLE_include_directive : require
// Directional blur of V' (Jackson 2016, Algorithm 1) and the orientation-
// tensor mode. Twin of kernels/directional_blur.cl and
// engine/cpu/directional_blur.cpp; per-pixel steps in
// shaders/directional_blur_math.glsl.
// entries: sign tensor
//
// Both: src (w*h*2) -> dst (w*h*2); window = (2r+1)^2 normalised Gaussian
// weights, raster order; outside the image the nearest pixel is used. Each
// invocation blurs PIX horizontally adjacent pixels; a window row's
// neighbours slide through registers, so each is loaded once for all PIX
// pixels, while every pixel still visits its window in the same order.

layout(local_size_x_id = 0, local_size_y_id = 1) in;

#include "directional_blur_math.glsl"

#define PIX 4

layout(std430, set = 0, binding = 0) readonly buffer Src { float src[]; };
layout(std430, set = 0, binding = 1) readonly buffer Window { float window[]; };
layout(std430, set = 0, binding = 2) writeonly buffer Dst { float dst[]; };
layout(push_constant) uniform Params {
  int width;
  int height;
  int radius;
} p;

vec2 fetch(int x, int y) {
  const int i = clamp(y, 0, p.height - 1) * p.width + clamp(x, 0, p.width - 1);
  return vec2(src[2 * i], src[2 * i + 1]);
}

void main() {
  const int x0 = int(gl_GlobalInvocationID.x) * PIX, y = int(gl_GlobalInvocationID.y);
  if (x0 >= p.width || y >= p.height) return;
  const int r = p.radius, n = 2 * r + 1;
  vec2 acc[PIX];
#if defined(ENTRY_SIGN)
  for (int o = 0; o < PIX; ++o) acc[o] = window[r * n + r] * fetch(x0 + o, y);
#else
  for (int o = 0; o < PIX; ++o) acc[o] = vec2(0.0);
#endif
  for (int s = -r; s <= r; ++s) {
    // q[o] = neighbour (x0 + o + l, y + s) for the current l.
    vec2 q[PIX];
    for (int o = 0; o < PIX; ++o) {
#if defined(ENTRY_SIGN)
      q[o] = fetch(x0 + o - r, y + s);
#else
      q[o] = double_angle(fetch(x0 + o - r, y + s));
#endif
    }
    for (int l = -r; l <= r; ++l) {
      const float g = window[(s + r) * n + (l + r)];
#if defined(ENTRY_SIGN)
      if (l != 0 || s != 0) {
        for (int o = 0; o < PIX; ++o) acc[o] = sign_accumulate(acc[o], q[o], g);
      }
#else
      for (int o = 0; o < PIX; ++o) acc[o] += g * q[o];
#endif
      for (int o = 0; o < PIX - 1; ++o) q[o] = q[o + 1];
#if defined(ENTRY_SIGN)
      q[PIX - 1] = fetch(x0 + PIX + l, y + s);
#else
      q[PIX - 1] = double_angle(fetch(x0 + PIX + l, y + s));
#endif
    }
  }
  for (int o = 0; o < PIX; ++o) {
    if (x0 + o >= p.width) break;
#if defined(ENTRY_TENSOR)
    const vec2 outv = tensor_resolve(acc[o]);
#else
    const vec2 outv = acc[o];
#endif
    const int i = y * p.width + x0 + o;
    dst[2 * i] = outv.x;
    dst[2 * i + 1] = outv.y;
  }
}
