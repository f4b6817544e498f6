// The tissue-motion needle detector of Chen (CMU thesis, §4.1.3): the needle
// is where the tissue moves along the insertion. For two consecutive frames:
//
//   1. Brox flow on the engine's backend (cpu, vulkan or opencl);
//   2. the robust global affine motion (the probe's) removed;
//   3. the min-cut moving/static labelling of the residual flow, directed
//      along the kinematic insertion direction (Eq. 4.5), with the previous
//      pair's mask as the temporal prior;
//   4. of the moving regions (8-connected), the largest that comes within
//      `searchRadiusPx` of the kinematic shaft;
//   5. two candidate axes through its centroid, each signed towards the
//      kinematic direction: the first principal component (region_axis.hpp)
//      and the region's mean residual flow; the one closer in angle to the
//      kinematics is the needle's;
//   6. the tip where that axis leaves the region: the furthest region pixel
//      along it, in the insertion direction, within `tipCorridorPx` of it;
//      the entry where the axis crosses the kinematic entry row.
//
// ok = false, with the reason, when no region moves near the kinematics, the
// region is smaller than `minAreaPx`, it moves against the insertion, it has
// no axis, or the axis is more than `maxAngleDifferenceDeg` off the
// kinematic angle.
#pragma once

#include <Eigen/Core>
#include <cstddef>

#include "strand/backend.hpp"
#include "strand/image.hpp"
#include "strand/motion/label_mask.hpp"
#include "strand/motion/motion_segmentation.hpp"
#include "strand/optical_flow.hpp"
#include "strand/tracking/needle/needle_detection.hpp"
#include "strand/tracking/needle/needle_line.hpp"

namespace strand::tracking::needle {

struct FlowDetectorParams {
  // The Brox flow (engine defaults).
  FlowParams flow;
  // Chen's lambda 1.5, k 2, alpha 3, xi_static 1. `direction` is ignored:
  // each pair takes the kinematic insertion direction.
  motion::MotionSegmentationParams segmentation;
  // A moving region counts when one of its pixels is this close to the
  // kinematic shaft (the segment entry -> tip, extended beyond the tip as a
  // ray). The nominal kinematics are 20-25 px off at 480 px in the
  // generated sequences, and the dragged tissue spreads about 8 px.
  double searchRadiusPx = 30.0;
  // Regions of fewer pixels are speckle, not a needle.
  std::size_t minAreaPx = 20;
  // The largest angle between the detected axis and the kinematic one.
  // Chen's flow detector has 18-22 degrees mean angle error (Table 4.1), so
  // it is looser than the Hough detector's 8 degrees.
  double maxAngleDifferenceDeg = 20.0;
  // Half-width of the band around the axis in which the tip is searched
  // (px): the region's ragged edge must not move the tip sideways.
  double tipCorridorPx = 2.0;
  // The region's mean residual flow must point along the insertion: an
  // advancing needle drags the tissue forwards, while tissue that relaxes
  // after the needle stops (or a withdrawal) moves backwards, and Eq. 4.5's
  // |v . d| labels both as moving.
  bool requireForwardMotion = true;
  // Carry each pair's mask into the next pair's segmentation (the temporal
  // prior, alpha above).
  bool temporalPrior = true;

  // InvalidArgument naming the offending parameter (also the flow's and the
  // segmentation's).
  void validate() const;
};

// What one pair left behind, for overlays, benchmarks and tests.
struct FlowDetectorTrace {
  motion::LabelMask moving;  // the min-cut labelling, every region
  motion::LabelMask region;  // the region taken (empty when none)
  std::size_t regions = 0;   // 8-connected moving regions
  double flowMs = 0, affineMs = 0, segmentationMs = 0, axisMs = 0;
};

class FlowNeedleDetector {
 public:
  static constexpr const char* kName = "flow";

  // The backend must outlive the detector. Validates the parameters.
  explicit FlowNeedleDetector(Backend& backend, const FlowDetectorParams& params = {});

  // The needle between `previous` and `current` (1 channel, grey in [0, 1],
  // the same size), near `kinematic`, the kinematic estimate at `current`
  // (its entry's row is the entry row). InvalidImage for empty frames,
  // other channel counts or sizes that differ; InvalidArgument for a
  // non-finite or degenerate kinematic line.
  NeedleDetection detect(const Image& previous, const Image& current, const NeedleLine& kinematic);
  // The same from a flow already computed (2 channels, previous -> current),
  // e.g. by a pipeline stream.
  NeedleDetection detectFromFlow(const Image& flow, const NeedleLine& kinematic);

  const FlowDetectorParams& params() const { return params_; }
  const FlowDetectorTrace& trace() const { return trace_; }
  // Forgets the previous mask (a new sequence).
  void reset();

 private:
  Backend& backend_;
  FlowDetectorParams params_;
  FlowDetectorTrace trace_;
  motion::LabelMask previous_;
};

}  // namespace strand::tracking::needle
