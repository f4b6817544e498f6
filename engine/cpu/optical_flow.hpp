// cpu implementation of the Brox optical-flow stage: the reference that the
// GPU twins (shaders/optical_flow.comp, kernels/optical_flow.cl) follow pass
// for pass and operation for operation (red-black SOR, so the update order
// is the same everywhere).
#pragma once

#include <cstddef>
#include <vector>

#include "strand/optical_flow.hpp"

namespace strand::cpu {

// Floats of scratch opticalFlow() needs for a width x height frame.
std::size_t opticalFlowScratchFloats(const FlowParams& params, int width, int height);

// Flow from frame1 to frame2 (each w*h floats) into flow (w*h*2, interleaved
// u, v). params must be valid for the size.
void opticalFlow(const float* frame1, const float* frame2, int width, int height, const FlowParams& params,
                 float* scratch, float* flow);

// Single passes of opticalFlow() on planar float images, a test hook:
// tests/optical_flow_passes_test.cpp checks each against hand-computed values
// and each GPU entry of the same name against them, level by level.
namespace flow_pass {
void blurRows(const float* src, float* dst, int w, int h, const std::vector<float>& taps, bool mirror);
void blurCols(const float* src, float* dst, int w, int h, const std::vector<float>& taps, bool mirror);
void downsample(const float* src, int ws, int hs, float* dst, int wd, int hd);
// coarse and fine hold u | v planes.
void upsample(const float* coarse, int wc, int hc, float* fine, int wf, int hf);
void gradient(const float* src, float* dx, float* dy, int w, int h, bool mirror);
}  // namespace flow_pass

}  // namespace strand::cpu
