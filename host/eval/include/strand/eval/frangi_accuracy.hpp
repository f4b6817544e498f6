// Accuracy of the Frangi stage against synthetic images with known
// geometry: direction on the centre line, sub-pixel peak position, winning
// scale against line width. The test suite asserts these numbers and
// `strand eval-frangi` prints them for docs/segmentation.md.
#pragma once

#include <string>
#include <vector>

#include "strand/backend.hpp"
#include "strand/io/json.hpp"

namespace strand::eval {

struct ErrorStats {
  int pixels = 0;
  double maxDeg = 0, medianDeg = 0, p95Deg = 0;
};

struct AccuracyRow {
  std::string test;     // e.g. "straight lines, direction"
  std::string setting;  // e.g. "w=2, 24 angles, bright+dark"
  std::string metric;   // e.g. "max error (deg)"
  double value = 0;
  double bound = 0;  // the test suite's bound
};

// Straight Gaussian-profile lines of width w at 24 angles (0..172.5 deg),
// bright and dark, sigma = sqrt(2) w: centre-line direction errors.
ErrorStats straightLineDirection(Backend& backend, double width);
// Worst distance (px) between the parabola-fitted V peak across the line and
// the true centre, for 12 angles of lines of width w.
double peakOffset(Backend& backend, double width);
// Winning sigma (from sigmas 1..6 step 0.25) at the centre of a line of
// width w.
double winningSigma(Backend& backend, double width);
// Centre-line direction error on a circle (curved thread) of radius r.
ErrorStats circleDirection(Backend& backend, double radius);
// Two lines crossing at `angleDeg`, measured farther than 6 sigma + 3 w
// from the crossing; the worse line of the two.
ErrorStats crossingDirection(Backend& backend, double angleDeg);
// A line of width 2 with Gaussian noise of the given sigma (contrast 0.4).
ErrorStats noisyLineDirection(Backend& backend, double noise);

std::vector<AccuracyRow> frangiAccuracyReport(Backend& backend);
std::string accuracyTable(const std::vector<AccuracyRow>& rows);
io::Json accuracyJson(const std::vector<AccuracyRow>& rows);

}  // namespace strand::eval
