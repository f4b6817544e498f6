// Per-sample math of the raw-frame conversion shared by shaders/convert.comp
// and kernels/convert.cl (common subset: shaders/dialect.glsl). The cpu twin
// is engine/cpu/convert.cpp, the host reference toGreyImage()
// (engine/core/image_view.cpp): the same operations in the same order.
#ifndef STRAND_CONVERT_MATH_GLSL
#define STRAND_CONVERT_MATH_GLSL

#include "dialect.glsl"

// Sample types, as strand::PixelType.
#define CONVERT_U8 0
#define CONVERT_U16 1
#define CONVERT_F32 2

// The sample starting `shift` bits into its 32-bit word: an 8/16-bit sample
// times `scale` (the float 1/255 or 1/65535), a float as it is.
INLINE float decodeSample(uint word, int shift, int type, float scale) {
  if (type == CONVERT_F32) return BITS_TO_FLOAT(word);
  const uint mask = type == CONVERT_U8 ? 0xFFu : 0xFFFFu;
  return TO_FLOAT((word >> shift) & mask) * scale;
}

// BT.601 luma, left to right, every product rounded (as cv::cvtColor's
// float path and toGreyImage()).
INLINE float lumaBt601(float r, float g, float b) {
  PRECISE float v = 0.299f * r + 0.587f * g + 0.114f * b;
  return v;
}

#endif  // STRAND_CONVERT_MATH_GLSL
