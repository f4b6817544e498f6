// Conversion of a caller's raw frame (8/16-bit or float samples, grey or
// colour, any row stride) into the engine's 1-channel float image, on the
// device. This is the stage's one host-side description, shared by the cpu,
// vulkan and opencl implementations (engine/cpu/convert.cpp,
// engine/gpu/convert.cpp, shaders/convert.comp, kernels/convert.cl,
// engine/stages/convert_stage.cpp). Pipeline::submit(ImageView) and
// Pipeline::submit(DeviceFrameView) run it before the first stage.
//
// The input port "raw" is a byte buffer: the rows exactly as they lie in the
// caller's memory, row y starting at byte y * stride, padded with anything up
// to a multiple of 4 bytes (rawBytes()). The programs read 32-bit words and
// extract 8/16-bit samples with shifts, so no 8/16-bit storage feature is
// needed. The result equals toGreyImage() of the same view: U8 / 255,
// U16 / 65535, F32 as is (each sample times the float reciprocal, the same
// expression everywhere), colour as 0.299 R + 0.587 G + 0.114 B evaluated
// left to right without fused multiply-add.
#pragma once

#include <cstddef>
#include <memory>

#include "strand/image_view.hpp"
#include "strand/stage.hpp"

namespace strand {

struct ConvertParams {
  PixelType type = PixelType::U8;
  PixelLayout layout = PixelLayout::Grey;
  // Bytes from one row to the next; 0 means tightly packed.
  std::size_t strideBytes = 0;

  // Throws InvalidArgument for a type or layout outside the enums, a stride
  // shorter than a row or not a multiple of the sample size, or a frame whose
  // byte offsets do not fit 31 bits.
  void validate(int width = 0, int height = 0) const;
  std::size_t rowBytes(int width) const;
  std::size_t stride(int width) const { return strideBytes ? strideBytes : rowBytes(width); }
  // Bytes the "raw" buffer must hold: (height - 1) strides plus one row,
  // rounded up to a whole 32-bit word.
  std::size_t rawBytes(int width, int height) const;
};

// The parameters describing a view's memory (its type, layout and stride).
ConvertParams convertParamsOf(const ImageView& view);

// in: "raw" (bytes, see above); out: "image" (1 channel).
std::unique_ptr<Stage> makeConvertStage(const ConvertParams& params);

}  // namespace strand
