// A caller's raw frame (u8/u16/f32 samples, grey or colour, any row stride)
// to the 1-channel float image. Twin of shaders/convert.comp and
// engine/cpu/convert.cpp; the per-sample math is in shaders/convert_math.glsl.
// entries: grey
//
// Arguments as in shaders/convert.comp: raw, dst, then width, height, stride,
// type, sampleBytes, channels, red, blue, scale.

#include "common.clh"
#include "convert_math.glsl"

// The sample at byte offset `at` (a multiple of its size, so it never
// straddles two words).
inline float sampleAt(__global const uint* raw, int at, int type, float scale) {
  return decodeSample(raw[at >> 2], (at & 3) * 8, type, scale);
}

KERNEL void convert_grey(__global const uint* raw, __global float* dst, int width, int height, int stride,
                         int type, int sampleBytes, int channels, int red, int blue, float scale) {
  const int x = get_global_id(0), y = get_global_id(1);
  if (x >= width || y >= height) return;
  const int at = y * stride + x * channels * sampleBytes;
  float v;
  if (channels == 1) {
    v = sampleAt(raw, at, type, scale);
  } else {
    v = lumaBt601(sampleAt(raw, at + red * sampleBytes, type, scale), sampleAt(raw, at + sampleBytes, type, scale),
                  sampleAt(raw, at + blue * sampleBytes, type, scale));
  }
  dst[y * width + x] = v;
}
