#version 450
#extension GL_GOOGLE_include_directive : require
// Bilinear remap, dst(x, y) = src(map(x, y)) (cv::remap INTER_LINEAR
// conventions). Twin of kernels/remap.cl and engine/cpu/remap.cpp; the
// bilinear blend is in shaders/remap_math.glsl.
// entries: bilinear
//
// buffers: 0 src (srcWidth*srcHeight*channels), 1 mapX, 2 mapY (source
//   coordinates of pixel i at [i * mapStride]; an interleaved map binds the
//   same buffer twice, mapY offset by one float through mapYOffset), 3 dst
// scalars: int srcWidth, srcHeight, width, height, channels, mapStride,
//   mapYOffset, border (0 constant, 1 replicate); float borderValue
// 2-D dispatch: global {width, height}

layout(local_size_x_id = 0, local_size_y_id = 1) in;

#include "remap_math.glsl"

layout(std430, set = 0, binding = 0) readonly buffer Src { float src[]; };
layout(std430, set = 0, binding = 1) readonly buffer MapX { float mapx[]; };
layout(std430, set = 0, binding = 2) readonly buffer MapY { float mapy[]; };
layout(std430, set = 0, binding = 3) writeonly buffer Dst { float dst[]; };
layout(push_constant) uniform Params {
  int srcWidth;
  int srcHeight;
  int width;
  int height;
  int channels;
  int mapStride;
  int mapYOffset;
  int border;
  float borderValue;
} p;

// One tap, with its own border rule.
float tap(int tx, int ty, int c) {
  const bool inside = tx >= 0 && tx < p.srcWidth && ty >= 0 && ty < p.srcHeight;
  if (!inside && p.border == 0) return p.borderValue;
  tx = clamp(tx, 0, p.srcWidth - 1);
  ty = clamp(ty, 0, p.srcHeight - 1);
  return src[(ty * p.srcWidth + tx) * p.channels + c];
}

void main() {
  const int x = int(gl_GlobalInvocationID.x), y = int(gl_GlobalInvocationID.y);
  if (x >= p.width || y >= p.height) return;
  const int i = y * p.width + x;
  float sx = mapx[i * p.mapStride];
  float sy = mapy[i * p.mapStride + p.mapYOffset];
  const int o = i * p.channels;
  // A comparison is false for NaN: non-finite coordinates read borderValue.
  if (!(abs(sx) <= 3.0e38) || !(abs(sy) <= 3.0e38)) {
    for (int c = 0; c < p.channels; ++c) dst[o + c] = p.borderValue;
    return;
  }
  // Beyond one pixel outside every tap is outside: clamping changes nothing.
  sx = clamp(sx, -2.0, float(p.srcWidth) + 1.0);
  sy = clamp(sy, -2.0, float(p.srcHeight) + 1.0);
  const float fx0 = floor(sx), fy0 = floor(sy);
  const float ax = sx - fx0, ay = sy - fy0;
  const int xa = int(fx0), ya = int(fy0);
  if (xa >= 0 && ya >= 0 && xa + 1 < p.srcWidth && ya + 1 < p.srcHeight) {
    // All four taps inside (the common case): no border rule.
    const int s0 = (ya * p.srcWidth + xa) * p.channels, s1 = s0 + p.srcWidth * p.channels;
    for (int c = 0; c < p.channels; ++c) {
      dst[o + c] =
          bilinearMix(ax, ay, src[s0 + c], src[s0 + p.channels + c], src[s1 + c], src[s1 + p.channels + c]);
    }
    return;
  }
  for (int c = 0; c < p.channels; ++c) {
    dst[o + c] =
        bilinearMix(ax, ay, tap(xa, ya, c), tap(xa + 1, ya, c), tap(xa, ya + 1, c), tap(xa + 1, ya + 1, c));
  }
}
