#version 450
#extension GL_GOOGLE_include_directive : require
// A caller's raw frame (u8/u16/f32 samples, grey or colour, any row stride)
// to the 1-channel float image. Twin of kernels/convert.cl and
// engine/cpu/convert.cpp; the per-sample math is in shaders/convert_math.glsl.
// entries: grey
//
// buffers: 0 raw (the caller's rows as 32-bit words, row y at byte
//   y * stride), 1 dst (width*height floats)
// scalars: int width, height, stride (bytes), type (0 u8, 1 u16, 2 f32),
//   sampleBytes, channels (1, 3 or 4), red, blue (sample index of R and B
//   within a pixel); float scale
// 2-D dispatch: global {width, height}

layout(local_size_x_id = 0, local_size_y_id = 1) in;

#include "convert_math.glsl"

layout(std430, set = 0, binding = 0) readonly buffer Raw { uint raw[]; };
layout(std430, set = 0, binding = 1) writeonly buffer Dst { float dst[]; };
layout(push_constant) uniform Params {
  int width;
  int height;
  int stride;
  int type;
  int sampleBytes;
  int channels;
  int red;
  int blue;
  float scale;
} p;

// The sample at byte offset `at` (a multiple of its size, so it never
// straddles two words).
float sampleAt(int at) {
  return decodeSample(raw[at >> 2], (at & 3) * 8, p.type, p.scale);
}

void main() {
  const int x = int(gl_GlobalInvocationID.x), y = int(gl_GlobalInvocationID.y);
  if (x >= p.width || y >= p.height) return;
  const int at = y * p.stride + x * p.channels * p.sampleBytes;
  float v;
  if (p.channels == 1) {
    v = sampleAt(at);
  } else {
    v = lumaBt601(sampleAt(at + p.red * p.sampleBytes), sampleAt(at + p.sampleBytes),
                  sampleAt(at + p.blue * p.sampleBytes));
  }
  dst[y * p.width + x] = v;
}
