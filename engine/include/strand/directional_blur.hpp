// Directional blur of the vector field V' = v1 * V (Jackson 2016,
// Algorithm 1), plus an order-independent orientation-tensor mode. One
// host-side description for all backends.
#pragma once

#include <memory>
#include <vector>

#include "strand/stage.hpp"

namespace strand {

enum class BlurMode {
  // Algorithm 1: each pixel starts at G(0,0) V'(p) and visits its window in
  // raster order; a neighbour is added when its dot product with the running
  // sum is positive, subtracted otherwise. Border: nearest in-image pixel.
  Sign,
  // Averages the magnitude-weighted orientation tensor in its double-angle
  // form z = sum G |V'| e^{2i phi}; the result is |z| along arg(z)/2.
  Tensor,
};

struct BlurParams {
  float sigma = 1.5f;  // Gaussian window sigma in pixels
  BlurMode mode = BlurMode::Sign;

  // Window half-width: ceil(3 sigma), at least 1.
  static int radiusFor(float sigma);
  void validate(int width = 0, int height = 0) const;
};

// The normalised 2-D window G(l, s), (2r+1)^2 floats in raster order
// (s = -r..r rows, l = -r..r columns), summing to 1.
std::vector<float> makeBlurWindow(float sigma);

// in: "direction" (2 ch); out: "blurred_direction" (2 ch).
std::unique_ptr<Stage> makeDirectionalBlurStage(const BlurParams& params);

}  // namespace strand
