// Two-camera calibration from image pairs of a pattern: detection, each
// camera's intrinsics (cv::calibrateCamera), the joint refinement
// (cv::stereoCalibrate, intrinsics as a guess) and rectification
// (cv::stereoRectify). Pairs whose pattern is missing in either image are
// rejected with a reason; so are pairs over maxViewError after a first pass.
#pragma once

#include <array>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "strand/geometry/camera.hpp"
#include "strand/geometry/pattern.hpp"

namespace strand::geometry {

struct StereoCalibrationOptions {
  int minViews = 3;         // fewer usable pairs is an error
  double maxViewError = 0;  // px; pairs above it are dropped and the rest re-calibrated (0: keep all)
  double rectifyAlpha = 0;  // cv::stereoRectify alpha: 0 only valid pixels, 1 all source pixels
  double maxFocalUncertainty =
      0.01;       // relative std of fx or fy above which the calibration is ill-conditioned
  int flags = 0;  // extra cv::CALIB_* flags for both calibrations (e.g. CALIB_FIX_K3)
};

struct StereoViewReport {
  std::string left, right;  // names (paths) of the pair
  bool used = false;
  std::string reason;                // why it was rejected
  double rmsLeft = 0, rmsRight = 0;  // px, from cv::stereoCalibrate, used pairs only
};

struct StereoCalibrationResult {
  StereoRig rig;   // K, D, R, T, E, F from stereoCalibrate; R1, R2, P1, P2, Q from stereoRectify
  double rms = 0;  // overall RMS reprojection error (px)
  std::vector<StereoViewReport> views;
  int usedViews = 0;
  // Standard deviations of (fx, fy, cx, cy) in px from each camera's own
  // calibration (cv::calibrateCamera), for judging the result.
  std::array<double, 4> stdLeft{0, 0, 0, 0}, stdRight{0, 0, 0, 0};
};

// Image pairs in memory (8-bit grey or colour). names label the report.
// Throws InvalidArgument on mismatched lists, too few detections, or an
// ill-conditioned calibration (views too similar to fix the focal length).
StereoCalibrationResult calibrateStereo(const std::vector<cv::Mat>& left, const std::vector<cv::Mat>& right,
                                        const std::vector<std::string>& leftNames,
                                        const std::vector<std::string>& rightNames,
                                        const PatternSpec& pattern,
                                        const StereoCalibrationOptions& options = {});
// The same from files; an unreadable file rejects its pair.
StereoCalibrationResult calibrateStereoFiles(const std::vector<std::string>& leftPaths,
                                             const std::vector<std::string>& rightPaths,
                                             const PatternSpec& pattern,
                                             const StereoCalibrationOptions& options = {});

}  // namespace strand::geometry
