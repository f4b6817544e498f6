// Bilinear remap, dst(x, y) = src(map(x, y)) (cv::remap INTER_LINEAR
// conventions). Twin of shaders/remap.comp and engine/cpu/remap.cpp; the
// bilinear blend is in shaders/remap_math.glsl.
// entries: bilinear
//
// Arguments as in shaders/remap.comp: src, mapX, mapY, dst, then srcWidth,
// srcHeight, width, height, channels, mapStride, mapYOffset, border,
// borderValue.

#include "common.clh"
#include "remap_math.glsl"

// One tap, with its own border rule.
inline float tap(__global const float* src, int srcWidth, int srcHeight, int channels, int border,
                 float borderValue, int tx, int ty, int c) {
  const bool inside = tx >= 0 && tx < srcWidth && ty >= 0 && ty < srcHeight;
  if (!inside && border == 0) return borderValue;
  tx = clamp(tx, 0, srcWidth - 1);
  ty = clamp(ty, 0, srcHeight - 1);
  return src[(ty * srcWidth + tx) * channels + c];
}

KERNEL void remap_bilinear(__global const float* src, __global const float* mapx, __global const float* mapy,
                           __global float* dst, int srcWidth, int srcHeight, int width, int height,
                           int channels, int mapStride, int mapYOffset, int border, float borderValue) {
  const int x = get_global_id(0), y = get_global_id(1);
  if (x >= width || y >= height) return;
  const int i = y * width + x;
  float sx = mapx[i * mapStride];
  float sy = mapy[i * mapStride + mapYOffset];
  const int o = i * channels;
  // A comparison is false for NaN: non-finite coordinates read borderValue.
  if (!(fabs(sx) <= 3.0e38f) || !(fabs(sy) <= 3.0e38f)) {
    for (int c = 0; c < channels; ++c) dst[o + c] = borderValue;
    return;
  }
  // Beyond one pixel outside every tap is outside: clamping changes nothing.
  sx = clamp(sx, -2.0f, (float)srcWidth + 1.0f);
  sy = clamp(sy, -2.0f, (float)srcHeight + 1.0f);
  const float fx0 = floor(sx), fy0 = floor(sy);
  const float ax = sx - fx0, ay = sy - fy0;
  const int xa = (int)fx0, ya = (int)fy0;
  if (xa >= 0 && ya >= 0 && xa + 1 < srcWidth && ya + 1 < srcHeight) {
    // All four taps inside (the common case): no border rule.
    const int s0 = (ya * srcWidth + xa) * channels, s1 = s0 + srcWidth * channels;
    for (int c = 0; c < channels; ++c) {
      dst[o + c] =
          bilinearMix(ax, ay, src[s0 + c], src[s0 + channels + c], src[s1 + c], src[s1 + channels + c]);
    }
    return;
  }
  for (int c = 0; c < channels; ++c) {
    dst[o + c] = bilinearMix(ax, ay, tap(src, srcWidth, srcHeight, channels, border, borderValue, xa, ya, c),
                             tap(src, srcWidth, srcHeight, channels, border, borderValue, xa + 1, ya, c),
                             tap(src, srcWidth, srcHeight, channels, border, borderValue, xa, ya + 1, c),
                             tap(src, srcWidth, srcHeight, channels, border, borderValue, xa + 1, ya + 1, c));
  }
}
