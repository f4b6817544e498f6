#include "cpu/convert.hpp"

#include <bit>
#include <cstddef>

#include "cpu/cpu_backend.hpp"

namespace strand::cpu {
namespace {

// As decodeSample() in shaders/convert_math.glsl.
float decodeSample(std::uint32_t word, int shift, PixelType type, float scale) {
  if (type == PixelType::F32) return std::bit_cast<float>(word);
  const std::uint32_t mask = type == PixelType::U8 ? 0xFFu : 0xFFFFu;
  return static_cast<float>((word >> shift) & mask) * scale;
}

// As lumaBt601() there and toGreyImage(): left to right, no contraction
// (the engine builds with -ffp-contract=off).
float lumaBt601(float r, float g, float b) {
  return 0.299f * r + 0.587f * g + 0.114f * b;
}

}  // namespace

void convert(const std::uint32_t* raw, float* dst, int width, int height, const ConvertParams& params) {
  const int sampleBytes = static_cast<int>(bytesPerSample(params.type));
  const int channels = channelsOf(params.layout);
  const bool bgr = params.layout == PixelLayout::BGR || params.layout == PixelLayout::BGRA;
  const int red = bgr ? 2 : 0;
  const int blue = bgr ? 0 : 2;
  const float scale = params.type == PixelType::U8 ? 1.0f / 255.0f : 1.0f / 65535.0f;
  const auto stride = static_cast<std::ptrdiff_t>(params.stride(width));
  const PixelType type = params.type;
  auto sampleAt = [&](std::ptrdiff_t at) {
    return decodeSample(raw[at >> 2], static_cast<int>(at & 3) * 8, type, scale);
  };
  parallelFor(height, [&](int y0, int y1) {
    for (int y = y0; y < y1; ++y) {
      float* out = dst + static_cast<std::ptrdiff_t>(y) * width;
      for (int x = 0; x < width; ++x) {
        const std::ptrdiff_t at = y * stride + static_cast<std::ptrdiff_t>(x) * channels * sampleBytes;
        out[x] = channels == 1 ? sampleAt(at)
                               : lumaBt601(sampleAt(at + red * sampleBytes), sampleAt(at + sampleBytes),
                                           sampleAt(at + blue * sampleBytes));
      }
    }
  });
}

}  // namespace strand::cpu
