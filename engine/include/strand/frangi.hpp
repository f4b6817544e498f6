// Hessian + Frangi vesselness with a Steger-style ridge direction
// (Jackson 2016, section 3.3.1, Eq. 3.1). This is the stage's one host-side
// description: its parameters, their defaults and their validation, shared by
// the cpu, vulkan and opencl implementations.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "strand/stage.hpp"

namespace strand {

enum class Polarity {
  Bright,  // bright ridges on a dark background: keep lambda2 < 0
  Dark,    // dark ridges on a bright background: keep lambda2 > 0
};

struct FrangiParams {
  // Gaussian scales in pixels. Several scales give the per-pixel maximum V
  // and the index of the winning scale.
  std::vector<float> sigmas{2.0f};
  // Blobness sensitivity (R_B = lambda1 / lambda2). Frangi's and
  // scikit-image's default.
  float beta = 0.5f;
  // Structureness sensitivity on S = sqrt(lambda1^2 + lambda2^2), for images
  // in [0,1] with sigma^2-normalised Hessians: scikit-image 0.19's `gamma`.
  float c = 15.0f;
  // When set, c = max(S) / 2 per scale (1 if S is zero everywhere).
  bool cAuto = false;
  Polarity polarity = Polarity::Bright;

  // Kernel half-width for sigma: ceil(4 sigma), at least 1.
  static int radiusFor(float sigma);
  // Throws InvalidArgument naming the offending parameter. With width and
  // height > 0 it also checks that every kernel fits in the image.
  void validate(int width = 0, int height = 0) const;
};

// Gaussian-derivative taps of one scale: g0 (smoothing), g1 (first
// derivative) and g2 (second derivative), each 2r+1 long, sampled and then
// corrected so that their moments are exact on the integer grid:
// sum g0 = 1, sum k g1(k) = -1, sum k^2 g2(k) = 2 and sum g2 = 0.
struct GaussianDerivativeKernels {
  int radius = 0;
  std::vector<float> taps;  // g0 | g1 | g2, 3 * (2r+1) floats
  const float* g0() const { return taps.data(); }
  const float* g1() const { return taps.data() + (2 * radius + 1); }
  const float* g2() const { return taps.data() + 2 * (2 * radius + 1); }
};
GaussianDerivativeKernels makeGaussianDerivativeKernels(float sigma);

// in: "image" (1 ch, [0,1]); out: "vesselness" (1 ch V), "direction"
// (2 ch V' = v1 V) and "scale" (1 ch, index of the winning sigma).
std::unique_ptr<Stage> makeFrangiStage(const FrangiParams& params);

}  // namespace strand
