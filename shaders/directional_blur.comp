#version 450
// Directional blur of V' (Jackson 2016, Algorithm 1) and the orientation-
// tensor mode. Twin of kernels/directional_blur.cl and
// engine/cpu/directional_blur.cpp.
// entries: sign tensor
//
// Both: src (w*h*2) -> dst (w*h*2); window = (2r+1)^2 normalised Gaussian
// weights, raster order; outside the image the nearest pixel is used.

layout(local_size_x_id = 0, local_size_y_id = 1) in;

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
  const int x = int(gl_GlobalInvocationID.x), y = int(gl_GlobalInvocationID.y);
  if (x >= p.width || y >= p.height) return;
  const int r = p.radius, n = 2 * r + 1;
  vec2 outv;
#if defined(ENTRY_SIGN)
  // Fixed visiting order: centre first, then raster order; a neighbour is
  // added when it agrees with the running sum, subtracted otherwise.
  vec2 v = window[r * n + r] * fetch(x, y);
  for (int s = -r; s <= r; ++s) {
    for (int l = -r; l <= r; ++l) {
      if (l == 0 && s == 0) continue;
      const float g = window[(s + r) * n + (l + r)];
      const vec2 q = fetch(x + l, y + s);
      const float d = v.x * q.x + v.y * q.y;
      if (d > 0.0) {
        v += g * q;
      } else {
        v -= g * q;
      }
    }
  }
  outv = v;
#endif
#if defined(ENTRY_TENSOR)
  // Double-angle average: z = sum g |q| (cos 2phi, sin 2phi).
  vec2 z = vec2(0.0);
  for (int s = -r; s <= r; ++s) {
    for (int l = -r; l <= r; ++l) {
      const float g = window[(s + r) * n + (l + r)];
      const vec2 q = fetch(x + l, y + s);
      const float m2 = q.x * q.x + q.y * q.y;
      if (m2 > 0.0) {
        const float inv = 1.0 / sqrt(m2);
        z.x += g * (q.x * q.x - q.y * q.y) * inv;
        z.y += g * (2.0 * q.x * q.y) * inv;
      }
    }
  }
  const float m = sqrt(z.x * z.x + z.y * z.y);
  outv = vec2(0.0);
  if (m > 0.0) {
    const float c2 = z.x / m;
    const float cx = sqrt(max(0.0, 0.5 * (1.0 + c2)));
    const float sy = sqrt(max(0.0, 0.5 * (1.0 - c2)));
    outv = vec2(m * cx, m * (z.y < 0.0 ? -sy : sy));
  }
#endif
  const int i = y * p.width + x;
  dst[2 * i] = outv.x;
  dst[2 * i + 1] = outv.y;
}
