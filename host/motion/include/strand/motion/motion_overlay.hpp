// The needle found by motion segmentation drawn over its frame, for a person
// to watch a run (strand motion-segment --overlay): the moving region's
// outline, its principal axis through the centroid and the tip.
#pragma once

#include <opencv2/core.hpp>

#include "strand/image.hpp"
#include "strand/motion/label_mask.hpp"
#include "strand/motion/region_axis.hpp"

namespace strand::motion {

// Over the grey frame (1 channel in [0,1], as io::greyPicture): the outline
// of mask in green, the axis in yellow from the far end of the region to
// the tip (or a line of +-2 major standard deviations through the centroid
// when there is no tip), the tip as a red circle. An empty mask leaves the
// frame as it is. 8-bit BGR of the frame's size. Throws InvalidImage on a
// size mismatch.
cv::Mat motionOverlay(const Image& grey, const LabelMask& mask, const RegionAxis& axis);

}  // namespace strand::motion
