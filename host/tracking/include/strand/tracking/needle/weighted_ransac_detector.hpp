// The curved-needle detector of Chen §3.1, Algorithm 1 (chapter 3): the
// candidate pixels pass an intensity and a Sobel threshold and lie in a band
// around the previous needle; each carries the weight w_I·w_G·w_T·w_D; a
// third-order polynomial (lateral offset as a cubic of the axial
// coordinate, in the reference needle's frame) is fitted by weighted least
// squares inside RANSAC, each model scored by the weight of its inliers
// times w_K, the penalty for an entry point that moves away. The tip is the
// furthest inlier along the curve. When the tip, entry or angle test fails
// the straight-line (Hough) detection is returned instead.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "strand/tracking/needle/needle_detection.hpp"
#include "strand/tracking/needle/needle_line.hpp"

namespace strand::tracking::needle {

struct WeightedRansacOptions {
  double roiMargin = 20.0;  // px around the reference entry -> tip box (§3.1)
  int medianKernel = 3;     // against speckle (§3.1; the size is ours), 1 = off
  // The intensity (threshold and w_I) is the white top-hat of the region
  // (as in HoughOptions::topHatSize; 1 = the region itself).
  int topHatSize = 11;  // px
  // The tip is the furthest inlier where the curve lies on a ridge this
  // much brighter than the tissue to either side (as in HoughOptions).
  double profileHalfWidth = 1.5;  // px
  double minContrast = 30.0;      // grey levels
  double minTipRun = 4.0;         // px
  // ... and at least this fraction of the median ridge peak of the shaft
  // found so far (the detected segment, or the fitted curve between its
  // inliers), so that bright speckle past the tip is not needle (ours).
  double shaftFraction = 0.7;
  // ... and is not a line across the axis: no direction more than
  // maxRidgeAngleDeg from the axis is minContrast brighter than the axis
  // over ±crossingHalfLength px (a tissue interface past the tip; ours).
  double crossingHalfLength = 6.0;  // px
  double maxRidgeAngleDeg = 20.0;   // degrees
  // Candidates: grey level and Sobel magnitude both at least their Otsu
  // threshold in the region, and within outlierBand px of the previous
  // needle (§3.1: 10 px, 25 px for a large curve).
  double outlierBand = 10.0;
  // w_T = exp(-(a_T - a)/tipScale), a the axial coordinate, a_T the
  // deepest candidate's (the thesis' constant c; the value is ours).
  double tipScale = 40.0;  // px
  // w_D = differenceFloor + (1 - differenceFloor)·(min-max normalised
  // |I - I_previous|): with a floor, a pixel that did not change (a paused
  // needle) is not vetoed by the product. 1 = no w_D.
  double differenceFloor = 0.5;
  int iterations = 300;         // RANSAC samples (It_max)
  double inlierDistance = 2.0;  // px, across the curve
  double minLength = 30.0;      // px of reference length below which the line is used (§3.1)
  int minCandidates = 24;
  // The tests against the reference (§3.1); failing any returns the line.
  double maxTipDistance = 40.0;        // px
  double maxEntryDistance = 30.0;      // px
  double maxAngleDifferenceDeg = 8.0;  // entry -> tip vs the reference angle
  std::uint32_t seed = 1;              // the RNG is seeded per call: same input, same curve
  // InvalidArgument naming the field.
  void validate() const;
};

// The needle in `frame` (CV_8UC1). `reference` is the kinematic (or filter)
// estimate: the region, the axis frame, the entry row (reference.entry.y())
// and the tests. `previousShaft` is the previous frame's detected shaft
// (NeedleDetection::shaft); empty means the straight line's shaft when it is
// ok (the thesis' straight-line approximation), else the reference line. `previous` is
// the previous frame for w_D (empty: w_D = 1). `straightLine` is the Hough
// detection of the same frame, returned (detector "ransac", fellBack = true,
// reason = the failed test) when the curve fails. InvalidImage for a bad
// frame, InvalidArgument when the region lies outside the image.
NeedleDetection detectNeedleWeightedRansac(const cv::Mat& frame, const cv::Mat& previous,
                                           const NeedleLine& reference,
                                           const std::vector<Eigen::Vector2d>& previousShaft,
                                           const NeedleDetection& straightLine,
                                           const WeightedRansacOptions& options = {});

}  // namespace strand::tracking::needle
