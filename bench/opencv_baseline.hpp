// The OpenCV-composed CPU baseline of the Frangi stage, shared by
// strand_bench and strand_microbench: per scale three cv::sepFilter2D calls
// (Ixx, Ixy, Iyy with Strand's Gaussian-derivative taps, radius ceil(4 sigma),
// BORDER_REFLECT) and a plain per-pixel eigen-analysis loop computing V. It
// computes only V (no direction, no scale index): the cheapest form of the
// same computation.
#pragma once

#include <opencv2/core.hpp>
#include <vector>

#include "strand/frangi.hpp"

namespace strand::bench {

struct BaselineScratch {
  cv::Mat ixx, ixy, iyy;
  std::vector<cv::Mat> kx, ky;  // per scale: kernels for Ixx, Ixy, Iyy
  std::vector<float> sigmas;
};

// Builds the kernels of every scale of params once.
BaselineScratch prepareBaseline(const FrangiParams& params);

// V of a CV_32FC1 image in [0,1] into v (CV_32FC1, same size): the maximum
// over the scales. filterMs, when given, receives the time spent in
// sepFilter2D (the rest is the eigen loop).
void opencvBaselineFrangi(const cv::Mat& src, const FrangiParams& params, BaselineScratch& scratch,
                          cv::Mat& v, double* filterMs = nullptr);

}  // namespace strand::bench
