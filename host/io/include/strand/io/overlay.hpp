// Overlays: a result drawn over the frame it came from, for a person to
// watch a run (strand frangi --overlay).
#pragma once

#include <opencv2/core.hpp>

#include "strand/image.hpp"

namespace strand::io {

// A 1-channel grey image in [0,1] as 8-bit BGR.
cv::Mat greyPicture(const Image& grey);

// The ridge magnitude of direction (2 ch, V' = v1 V) in false colour with the
// direction hue (directionPicture), blended over the grey frame: each pixel's
// opacity is its magnitude, so the background stays the frame.
cv::Mat ridgeOverlay(const Image& grey, const Image& direction);

}  // namespace strand::io
