// The image region the needle detectors search (Chen §3.1, §4.1.2): the box
// from the kinematic tip to the kinematic entry point, grown by a margin
// (20 px in the thesis), and the checks every detector makes on its frames.
#pragma once

#include <opencv2/core.hpp>
#include <string>

#include "strand/tracking/needle/needle_line.hpp"

namespace strand::tracking::needle {

// The box around kinematic.entry -> kinematic.tip grown by `margin` px on
// every side, clipped to the image. InvalidArgument, naming the box and the
// image size, when nothing of it is inside the image or the line is not
// finite.
cv::Rect detectionRegion(const NeedleLine& kinematic, cv::Size image, double margin);

// InvalidImage naming `detector` when the frame is empty or not CV_8UC1, or
// when `previous` is neither empty nor a CV_8UC1 frame of the same size.
void requireDetectorFrames(const cv::Mat& frame, const cv::Mat& previous, const std::string& detector);

// The median-filtered region (§3.1 pre-processing against speckle); a
// kernel of 1 copies it.
cv::Mat filteredRegion(const cv::Mat& frame, const cv::Rect& region, int medianKernel);

// The region minus its grey opening by a size x size ellipse: thin bright
// structures (the shaft) stay, broad bright tissue layers go.
cv::Mat whiteTopHat(const cv::Mat& region, int size);

// Otsu's threshold of the region's rows below `entryRow` (region
// coordinates): the needle is only under the skin, and the dark gel above it
// would otherwise split the histogram into gel and tissue. The whole region
// when fewer than two rows lie below.
double otsuBelowEntryRow(const cv::Mat& region, double entryRow);

}  // namespace strand::tracking::needle
