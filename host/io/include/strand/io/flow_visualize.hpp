// The Middlebury colour coding of a flow field (Baker et al., IJCV 2011):
// hue is the direction, saturation the magnitude relative to maxMagnitude,
// on the 55-colour wheel of the benchmark's colorcode.cpp.
#pragma once

#include <opencv2/core.hpp>

#include "strand/image.hpp"

namespace strand::io {

// 8-bit BGR picture of a 2-channel flow. maxMagnitude <= 0 scales by the
// largest known magnitude of the field; unknown flow (isKnownFlow) is black.
cv::Mat flowColourWheel(const Image& flow, float maxMagnitude = 0.0f);

}  // namespace strand::io
