// Synthetic thin-structure images with known geometry, the ground truth of
// the accuracy tests and the blur-mode evaluation: Gaussian-profile lines
// (straight and curved), bright or dark, with optional noise.
#pragma once

#include <cstdint>
#include <vector>

#include "strand/image.hpp"

namespace strand::eval {

struct LineSpec {
  double cx = 0, cy = 0;   // a point on the centre line (pixels)
  double angleRad = 0;     // direction of the line, from +x towards +y
  double width = 2.0;      // Gaussian profile standard deviation w (pixels)
  double amplitude = 0.5;  // peak contrast in [0,1] units
};

// background + sum of amplitude * exp(-d^2 / 2w^2), d = distance to the
// line; dark lines use negative amplitude.
Image renderLines(int width, int height, const std::vector<LineSpec>& lines, double background);

// A circle of radius r around (cx, cy) with a Gaussian profile.
Image renderCircle(int width, int height, double cx, double cy, double r, double w, double amplitude,
                   double background);

// Adds zero-mean Gaussian noise (fixed seed for repeatability).
void addNoise(Image& image, double sigma, std::uint32_t seed);

}  // namespace strand::eval
