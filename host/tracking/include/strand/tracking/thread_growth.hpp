// Pixel growth over a segmented image (Jackson 2016, section 3.5, Eq. 3.3
// and Algorithm 2): Dijkstra from seed pixels over the 8-neighbourhood, a
// step to pixel k costing |k| / V(k)^rho (|k| = 1, or sqrt(2) diagonally),
// pixels kept while their cost stays below L_max. V is normalised by its
// maximum first, so that L_max reads as "pixels of full-strength ridge"
// whatever the segmentation's scale.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "strand/image.hpp"

namespace strand::tracking {

struct GrowthOptions {
  // Eq. 3.3's power: larger rho keeps the growth on the ridge's centre line
  // and away from weak background responses.
  double rho = 2.0;
  // Algorithm 2's L_max: a pixel whose cost reaches it is not grown from.
  double maxCost = 60.0;
  // Normalised V below this is no thread at all (infinite cost).
  double minVesselness = 0.15;
  void validate() const;  // InvalidArgument naming the bad option
};

// The cost of one step onto a pixel of normalised vesselness v (Eq. 3.3).
double growthStepCost(double v, bool diagonal, double rho);

// The growth from a seed: cost and parent of every pixel (row-major index
// y * width + x; cost is infinite and parent -1 where not reached, the
// parent of a seed is -1) and the reached pixels in the order settled.
struct PixelGrowth {
  int width = 0, height = 0;
  std::vector<double> cost;
  std::vector<int> parent;
  std::vector<int> order;
  int index(int x, int y) const { return y * width + x; }
  Eigen::Vector2i pixel(int index) const { return {index % width, index / width}; }
  bool reached(int x, int y) const;
  // The pixels from the seed to (x, y), seed first; empty when not reached.
  std::vector<Eigen::Vector2i> pathTo(int x, int y) const;
};

// V normalised by its maximum (a 1-channel image; InvalidImage when it is
// empty, not 1-channel, non-finite or has no positive value).
Image normalisedVesselness(const Image& vesselness);

// Algorithm 2 on a 1-channel V from a seed pixel. InvalidArgument when the
// seed is outside the image or on a pixel below minVesselness.
PixelGrowth growPixels(const Image& vesselness, const Eigen::Vector2i& seed,
                       const GrowthOptions& options = {});

}  // namespace strand::tracking
