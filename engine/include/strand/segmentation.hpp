// One-call thin-structure segmentation: Frangi (+ optional directional
// blur) on any backend, through a one-slot pipeline.
#pragma once

#include <optional>
#include <vector>

#include "strand/backend.hpp"
#include "strand/directional_blur.hpp"
#include "strand/frangi.hpp"
#include "strand/image.hpp"

namespace strand {

struct SegmentationResult {
  Image vesselness;  // 1 ch V
  Image direction;   // 2 ch V' = v1 V
  Image scale;       // 1 ch winning-sigma index
  Image blurred;     // 2 ch, empty unless a blur was asked for
  std::vector<Timing> timings;
};

SegmentationResult segment(Backend& backend, const Image& grey, const FrangiParams& frangi,
                           const std::optional<BlurParams>& blur = std::nullopt);

}  // namespace strand
