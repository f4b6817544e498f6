// cpu implementation of the Brox optical-flow stage: the reference that the
// GPU twins (shaders/optical_flow.comp, kernels/optical_flow.cl) follow pass
// for pass and operation for operation (red-black SOR, so the update order
// is the same everywhere).
#pragma once

#include <cstddef>

#include "strand/optical_flow.hpp"

namespace strand::cpu {

// Floats of scratch opticalFlow() needs for a width x height frame.
std::size_t opticalFlowScratchFloats(const FlowParams& params, int width, int height);

// Flow from frame1 to frame2 (each w*h floats) into flow (w*h*2, interleaved
// u, v). params must be valid for the size.
void opticalFlow(const float* frame1, const float* frame2, int width, int height, const FlowParams& params,
                 float* scratch, float* flow);

}  // namespace strand::cpu
