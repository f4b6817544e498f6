// The image and end-point energies of the thread model in one view, and
// their forces (Jackson 2016, section 3.6.1-3.6.3, Eq. 3.5-3.11), measured on
// the segmented direction field V' = v1 V (SegmentationResult::direction, or
// its directional blur). Pixels are the raw (distorted) image's, integer
// coordinates at pixel centres, as geometry::projectFrame gives them.
//
// Readings of the garbled equations (docs/thread-tracking.md, "Curve
// iteration"):
//   Eq. 3.5   dE(p, t) = -(t . V(p))^2 / |V(p)|  = -|V| cos^2(angle(t, v1));
//   Eq. 3.6-7 f'(p) = -g_p grad_p dE, with t and the direction of V held
//             constant (the thesis's assumptions); only the normal part is
//             used (Eq. 3.10), so the gradient is taken along the image
//             normal n by central differences of the bilinear dE, and the
//             step is the Newton step -g_p dE_n / dE_nn where dE is convex
//             there, a search of the normal for the lowest dE otherwise
//             ("the local image region is actively searched");
//   Eq. 3.8-9 E_end = (-dE(p_end) - V_cl)^2, V_cl the cutoff magnitude: the
//             end is pulled to where the ridge fades to V_cl; its force is
//             the Gauss-Newton step along the tangent (Eq. 3.11).
#pragma once

#include <Eigen/Core>
#include <optional>

#include "strand/image.hpp"

namespace strand::tracking {

// A 2-channel V' field, bilinear. v1 is an eigenvector, so its sign is
// arbitrary from pixel to pixel: every sample is taken against a reference
// direction, each corner's vector flipped to agree with it before weighting.
class RidgeField {
 public:
  // Throws InvalidArgument unless the image has 2 channels and is not empty.
  explicit RidgeField(const Image& direction);

  int width() const { return image_->width(); }
  int height() const { return image_->height(); }
  bool inside(const Eigen::Vector2d& px) const;
  // V'(px), sign-aligned with `reference`; zero outside the image.
  Eigen::Vector2d sample(const Eigen::Vector2d& px, const Eigen::Vector2d& reference) const;
  // |V(px)|, bilinear on the magnitudes (sign-free).
  double magnitude(const Eigen::Vector2d& px) const;
  // Mean |V| over the whole image (the background mean of Eq. 3.8's V_cl).
  double meanMagnitude() const;

 private:
  const Image* image_;
};

// dE of Eq. 3.5 at a projected point with unit image tangent t (<= 0).
double pointEnergy(const RidgeField& field, const Eigen::Vector2d& p, const Eigen::Vector2d& t);

struct ForceOptions {
  double gain = 0.5;            // g_p of Eq. 3.6 (on the Newton step)
  double gradientStepPx = 0.5;  // central-difference step of the gradient
  double searchPx = 4.0;        // half-length of the normal search and the residual's
  double maxStepPx = 2.0;       // a force moves a point at most this far per iteration
  double endGain = 0.5;         // g_p,end of Eq. 3.9
  void validate() const;
};

// The normal force of Eq. 3.6-3.7 projected by Eq. 3.10, as an image
// displacement (pixels) along n = perp(t).
Eigen::Vector2d normalForce(const RidgeField& field, const Eigen::Vector2d& p, const Eigen::Vector2d& t,
                            const ForceOptions& options = {});

// The end-point force of Eq. 3.8-3.9 projected by Eq. 3.11, as an image
// displacement along t. `outward` is the unit tangent pointing off the
// curve (-t at u = 0, t at u = 1); cutoff is V_cl.
Eigen::Vector2d endForce(const RidgeField& field, const Eigen::Vector2d& p, const Eigen::Vector2d& outward,
                         double cutoff, const ForceOptions& options = {});

// E_end of Eq. 3.8 at one end.
double endEnergy(const RidgeField& field, const Eigen::Vector2d& p, const Eigen::Vector2d& t, double cutoff);

// The signed distance (pixels, along n = perp(t)) from p to the ridge centre
// line: the sub-pixel maximum of |V| on the normal within +-searchPx.
// nullopt when the strongest |V| there is below `minMagnitude` (no ridge).
std::optional<double> ridgeOffset(const RidgeField& field, const Eigen::Vector2d& p, const Eigen::Vector2d& t,
                                  double searchPx, double minMagnitude);

}  // namespace strand::tracking
