// cpu implementation of the Frangi stage. Scratch is planar here (an
// implementation detail); the ports match the GPU layouts exactly.
#pragma once

#include "strand/frangi.hpp"

namespace strand::cpu {

struct FrangiOutputs {
  float* vesselness;  // w*h
  float* direction;   // w*h*2, interleaved
  float* scale;       // w*h
};

// Runs every scale of params over src (w*h, values in [0,1]).
// scratch must hold 3*w*h floats (used only with c = auto).
void frangi(const float* src, int width, int height, const FrangiParams& params, float* scratch,
            const FrangiOutputs& out);

}  // namespace strand::cpu
