#version 450
// Directional blur of V' (Jackson 2016, Algorithm 1) and the orientation-
// tensor mode. Twin of kernels/directional_blur.cl and
// engine/cpu/directional_blur.cpp.
// entries: sign tensor
//
// Both: src (w*h*2) -> dst (w*h*2); window = (2r+1)^2 normalised Gaussian
// weights, raster order; outside the image the nearest pixel is used. Each
// invocation blurs PIX horizontally adjacent pixels; a window row's
// neighbours slide through registers, so each is loaded once for all PIX
// pixels, while every pixel still visits its window in the same order.

layout(local_size_x_id = 0, local_size_y_id = 1) in;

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

#if defined(ENTRY_TENSOR)
// Double-angle form weighted by magnitude: |q| (cos 2phi, sin 2phi).
vec2 doubleAngle(vec2 q) {
  const float m2 = q.x * q.x + q.y * q.y;
  if (m2 > 0.0) {
    const float inv = 1.0 / sqrt(m2);
    return vec2((q.x * q.x - q.y * q.y) * inv, (2.0 * q.x * q.y) * inv);
  }
  return vec2(0.0);
}
#endif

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
      q[o] = doubleAngle(fetch(x0 + o - r, y + s));
#endif
    }
    for (int l = -r; l <= r; ++l) {
      const float g = window[(s + r) * n + (l + r)];
#if defined(ENTRY_SIGN)
      if (l != 0 || s != 0) {
        for (int o = 0; o < PIX; ++o) {
          // Added when it agrees with the running sum, subtracted otherwise.
          const float d = acc[o].x * q[o].x + acc[o].y * q[o].y;
          const float sg = d > 0.0 ? g : -g;
          acc[o] += sg * q[o];
        }
      }
#else
      for (int o = 0; o < PIX; ++o) acc[o] += g * q[o];
#endif
      for (int o = 0; o < PIX - 1; ++o) q[o] = q[o + 1];
#if defined(ENTRY_SIGN)
      q[PIX - 1] = fetch(x0 + PIX + l, y + s);
#else
      q[PIX - 1] = doubleAngle(fetch(x0 + PIX + l, y + s));
#endif
    }
  }
  for (int o = 0; o < PIX; ++o) {
    if (x0 + o >= p.width) break;
    vec2 outv = acc[o];
#if defined(ENTRY_TENSOR)
    // Back from the double angle: |z| along arg(z)/2, with x >= 0.
    const vec2 z = acc[o];
    const float m = sqrt(z.x * z.x + z.y * z.y);
    outv = vec2(0.0);
    if (m > 0.0) {
      const float c2 = z.x / m;
      const float cx = sqrt(max(0.0, 0.5 * (1.0 + c2)));
      const float sy = sqrt(max(0.0, 0.5 * (1.0 - c2)));
      outv = vec2(m * cx, m * (z.y < 0.0 ? -sy : sy));
    }
#endif
    const int i = y * p.width + x0 + o;
    dst[2 * i] = outv.x;
    dst[2 * i + 1] = outv.y;
  }
}
