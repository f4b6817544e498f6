// The needle found in a recorded insertion without a nominal calibration:
// the line whose tip advances with the actuator's feedback length.
//
// 1. Background: the per-pixel median of the frames with the shortest
//    feedback lengths (the needle least inserted).
// 2. Candidates: in each frame, what grew brighter than the background
//    (frame − background shifted onto it by phase correlation, as the probe
//    moves the tissue; blurred, Otsu threshold, below the entry row),
//    cv::HoughLinesP on it, and the ends of its longest segments that are
//    not at the image's border.
// 3. Consensus across frames (RANSAC): the tip of a needle rotating about a
//    fixed centre is tip_i = c + k·l_i·R(θ_off)·(cos θ_i, sin θ_i) for the
//    feedback (l_i, θ_i); two candidates from two frames of different
//    lengths fix c, k and θ_off (a similarity), and each frame votes with
//    its candidate nearest the prediction. Tissue edges that the probe's
//    motion leaves in the difference do not advance with l, nor does the
//    shaft's near end; the model must sweep at least minSweep px into the
//    tissue.
// The model holds l_off at 0, so it is a selection of tips, not the
// calibration: the robust Eq. 4.3 fit (calibrateKinematics) follows.
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "strand/tracking/needle/kinematics.hpp"

namespace strand::tracking::needle {

struct InsertionSearchOptions {
  double backgroundFraction = 0.1;  // of the frames, the shortest lengths, as the background
  int minBackgroundFrames = 3;
  double blurSigma = 1.0;         // px, on the difference
  int candidateSegments = 30;     // longest Hough segments per frame whose ends are candidates
  double minSegmentLength = 6.0;  // px
  int borderMargin = 3;           // px: segment ends this close to the border are no candidates
  double tolerance = 3.0;         // px, a frame's vote: candidate within this of the prediction
  double minSweep = 8.0;          // px, the predicted tip's travel over the lengths seen
  int iterations = 4000;
  unsigned seed = 1;  // the draws are deterministic
  // InvalidArgument naming the field.
  void validate() const;
};

struct InsertionSearchResult {
  bool found = false;
  std::string reason;  // why not found
  // The consensus model: tip = centre + k·l·(cos(θ + θ_off), sin(θ + θ_off)).
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();  // px
  double k = 0.0;                                    // px per mm
  double thetaOffRad = 0.0;
  int votes = 0;                                     // frames with a candidate within tolerance
  std::vector<std::optional<Eigen::Vector2d>> tips;  // per frame, the voting candidate
};

// `frames`: CV_8UC1 of one size with their feedback, in capture order;
// `entryRow`: the skin row (candidates lie below it). InvalidArgument when
// the inputs do not match; a result with found = false when no model gets
// at least minVotes frames.
InsertionSearchResult searchInsertion(const std::vector<cv::Mat>& frames,
                                      const std::vector<ActuatorFeedback>& feedback, double entryRow,
                                      int minVotes, const InsertionSearchOptions& options = {});

}  // namespace strand::tracking::needle
