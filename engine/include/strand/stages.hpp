// The stages the engine ships, as pipeline operators.
#pragma once

#include <memory>

#include "strand/directional_blur.hpp"
#include "strand/frangi.hpp"
#include "strand/stage.hpp"

namespace strand {

// in: "image" (1 ch, [0,1]); out: "vesselness" (1 ch V), "direction"
// (2 ch V' = v1 V) and "scale" (1 ch, index of the winning sigma).
std::unique_ptr<Stage> makeFrangiStage(const FrangiParams& params);

// in: "direction" (2 ch); out: "blurred_direction" (2 ch).
std::unique_ptr<Stage> makeDirectionalBlurStage(const BlurParams& params);

}  // namespace strand
