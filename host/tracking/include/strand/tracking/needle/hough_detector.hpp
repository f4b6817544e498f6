// The straight-needle detector of Chen §4.1.2 and §3.1: a region of interest
// from the kinematics, an Otsu threshold, the probabilistic Hough transform,
// the longest line that passes the angle and entry-point tests, then the
// partial-visibility extension along the line and the frame-difference tip
// search.
#pragma once

#include <opencv2/core.hpp>

#include "strand/tracking/needle/needle_detection.hpp"
#include "strand/tracking/needle/needle_line.hpp"

namespace strand::tracking::needle {

struct HoughOptions {
  double roiMargin = 20.0;  // px around the kinematic entry -> tip box (§4.1.2)
  int medianKernel = 3;     // against speckle (§3.1; the size is ours), 1 = off
  // Otsu and HoughLinesP run on the white top-hat of the region (this size
  // of ellipse, ours; 1 = the region itself): a broad bright tissue layer
  // above the Otsu level would otherwise give lines anywhere in it.
  int topHatSize = 11;  // px, odd
  // cv::HoughLinesP on the Otsu mask (the thesis gives no values; ours).
  double rho = 1.0;             // px
  double thetaStepDeg = 0.5;    // degrees
  int votes = 25;               // accumulator threshold
  double minLineLength = 15.0;  // px
  double maxLineGap = 4.0;      // px
  // The maximum-difference tests (§4.1.2).
  double maxAngleDifferenceDeg = 8.0;  // line vs kinematic angle
  double maxEntryDistance = 30.0;      // px, line at the entry row vs kinematic entry
  // Partial-visibility extension (§3.1): from the deeper end of the line,
  // along its direction, up to the kinematic length plus this much.
  bool extend = true;
  double extensionReach = 20.0;   // px past the kinematic tip
  double profileHalfWidth = 1.5;  // px either side of the axis the profile takes its maximum over
  double minTipRun = 4.0;         // px: the shortest bright run that counts as needle
  // The shaft is a ridge: a line counts only when its median grey level is
  // this much above the tissue 4-7 px to either side (speckle makes short
  // Hough lines too), and the extension only goes on while the axis is at
  // least the Otsu level and this much above its sides, so that a bright
  // tissue layer past the tip does not extend the needle (ours).
  double minContrast = 30.0;  // grey levels
  // ... and at least this fraction of the median ridge peak of the shaft
  // found so far (the detected segment, or the fitted curve between its
  // inliers), so that bright speckle past the tip is not needle (ours).
  double shaftFraction = 0.7;
  // ... and is not a line across the axis: no direction more than
  // maxRidgeAngleDeg from the axis is minContrast brighter than the axis
  // over ±crossingHalfLength px (a tissue interface past the tip; ours).
  double crossingHalfLength = 6.0;  // px
  double maxRidgeAngleDeg = 20.0;   // degrees
  // Frame-difference tip search (§3.1, [47]): with a previous frame, the
  // tip is the furthest pixel along the axis whose grey level changed by at
  // least this much, when it lies within `differenceReach` px of the
  // intensity profile's end.
  bool frameDifference = true;
  double differenceThreshold = 40.0;  // grey levels (after the median filter)
  double differenceReach = 6.0;       // px
  // InvalidArgument naming the field.
  void validate() const;
};

// The needle in `frame` (CV_8UC1) near the kinematic estimate; `previous`
// (empty, or the previous frame of the same size) enables the
// frame-difference tip search. The entry row is kinematic.entry.y()
// (kinematicLine puts the entry on the skin row). Detector name "hough";
// ok = false with the reason when no line passes the tests. InvalidImage for
// a bad frame, InvalidArgument when the region lies outside the image.
NeedleDetection detectNeedleHough(const cv::Mat& frame, const cv::Mat& previous, const NeedleLine& kinematic,
                                  const HoughOptions& options = {});

}  // namespace strand::tracking::needle
