// Tissue-motion segmentation of Chen (CMU thesis, section 4.1.3, Eqs.
// 4.4-4.5): a binary labelling of the residual flow into static (L = 0) and
// moving (L = 1) pixels, minimising
//
//   E(L) = sum_x [ -L(x) xi_motion(x) - (1 - L(x)) xi_static ]
//        + lambda * sum_{4-neighbour pairs {x, x'}} [L(x) != L(x')] |v(x') - v(x)|
//
//   xi_motion(x) = k |v(x) . d|   (directed: d the unit insertion direction)
//                  k |v(x)|       (undirected)
//                  times alpha where the previous frame's mask is 1
//   xi_static    = 1
//
// Pixels outside an optional valid mask get xi_motion = 0 and no neighbour
// cost (they carry no flow evidence).
//
// The likelihoods enter as direct (negative) energies, exactly as Eq. 4.4
// writes them, not as -log likelihoods: a pixel on its own is labelled moving
// when xi_motion > xi_static, i.e. when it moves more than xi_static / k =
// 0.5 px along d at the defaults. The neighbour term is Eq. 4.4's
// -lambda sum xi_n read as a reward for neighbours that share a label, which
// is the same energy up to a constant; each unordered pair counts once.
// docs/motion-segmentation.md has the reconstruction of the garbled
// equation and what it implies.
//
// E is submodular (all pairwise weights are >= 0), so one s-t minimum cut
// gives its exact global minimum; the solver is Boost.Graph's
// boykov_kolmogorov_max_flow.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <optional>

#include "strand/image.hpp"
#include "strand/motion/label_mask.hpp"

namespace strand::motion {

struct MotionSegmentationParams {
  // Weight of the neighbour cost |v(x') - v(x)| (Chen: 1.5).
  double lambda = 1.5;
  // Scale of the motion likelihood (Chen: 2, tuned).
  double k = 2.0;
  // Temporal prior: xi_motion is multiplied by alpha where the previous mask
  // is 1 (Chen: 3). Must be > 0; 1 turns the prior off.
  double alpha = 3.0;
  // xi_static (Chen: 1).
  double staticLikelihood = 1.0;
  // Insertion direction in image axes (x right, y down); normalised before
  // use. Unset: the undirected mode xi_motion = k |v|.
  std::optional<Eigen::Vector2d> direction;

  // Throws InvalidArgument naming the offending parameter.
  void validate() const;
};

struct MotionSegmentation {
  LabelMask mask;  // 1 = moving
  std::size_t movingPixels = 0;
  // E(mask) as above; the global minimum over all labellings.
  double energy = 0;
  // Value of the maximum flow (= the minimum cut's capacity).
  double maxFlow = 0;
};

// xi_motion at one pixel for a flow vector (u, v).
double motionLikelihood(const MotionSegmentationParams& params, double u, double v, bool movedBefore);

// Optional per-pixel inputs of the energy, each empty or of the flow's size.
struct SegmentationInputs {
  // The previous frame's mask: the temporal prior multiplies xi_motion by
  // alpha where it is 1. Empty: no prior.
  LabelMask previous;
  // Pixels whose flow is meaningful. A pixel outside it carries no evidence:
  // xi_motion = 0 and no neighbour cost, so it is labelled static and does
  // not pull on its neighbours (e.g. pixels whose flow leaves the frame:
  // flowTargetsInFrame). Empty: every pixel is valid.
  LabelMask valid;
};

// E(labels) for `flow`. Validates like segmentMotion.
double segmentationEnergy(const Image& flow, const LabelMask& labels, const MotionSegmentationParams& params,
                          const SegmentationInputs& inputs = {});

// The exact minimiser of E. `flow` is the residual flow (after the global
// motion is removed), 2 channels, finite at the valid pixels. Among several minimisers it returns
// the one with the fewest moving pixels (the source side of the cut that BK
// leaves is the smallest one). Throws InvalidImage / InvalidArgument.
MotionSegmentation segmentMotion(const Image& flow, const MotionSegmentationParams& params,
                                 const SegmentationInputs& inputs = {});

// 1 where the flow's target x + w(x) lies inside the frame ([0, W-1] x
// [0, H-1]); elsewhere the pixel left the field of view and its flow is
// an extrapolation. Pass the full flow (before the affine removal).
LabelMask flowTargetsInFrame(const Image& flow);

}  // namespace strand::motion
