// Global affine motion of a dense flow field (the probe's motion in Chen's
// tissue-motion pipeline, thesis section 4.1.3), fitted robustly so that the
// local motion we look for does not bias it, and subtracted to leave the
// residual flow.
//
// Conventions: x is the column and y the row, in pixels, with (0, 0) at the
// centre of the top-left pixel; the flow has 2 channels, u (right) and
// v (down), in pixels per frame.
//
//   u(x, y) = a0 + a1 x + a2 y
//   v(x, y) = a3 + a4 x + a5 y
//
// Estimator (docs/motion-segmentation.md has the derivation): iteratively
// reweighted least squares on the residual vector length r = |f - A(x)|,
//   1. plain least squares start;
//   2. Huber weights w = min(1, cH s / r) until converged (convex: a unique
//      optimum whatever the start), with the scale s re-estimated each
//      iteration;
//   3. Tukey biweight w = (1 - (r / (cT s))^2)^2 for r < cT s, else 0, with s
//      frozen at its Huber value (redescending: gross outliers get exactly
//      zero weight, so they do not bias the fit at all).
// Scale: s = median(r) / sqrt(2 ln 2), the MAD-style estimate that is
// consistent for the Rayleigh-distributed length of a 2-D Gaussian residual
// with per-component standard deviation s; floored at minScale. The median
// makes the breakdown point 50%: more than half of the valid pixels moving
// otherwise than the probe defeats the fit (mask them out).
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstddef>

#include "strand/image.hpp"
#include "strand/motion/label_mask.hpp"

namespace strand::motion {

struct AffineMotion {
  // {a0, a1, a2, a3, a4, a5} as in the formula above.
  std::array<double, 6> a{0, 0, 0, 0, 0, 0};
  // The affine flow (u, v) at pixel coordinates (x, y).
  Eigen::Vector2d at(double x, double y) const {
    return {a[0] + a[1] * x + a[2] * y, a[3] + a[4] * x + a[5] * y};
  }
};

struct AffineFitParams {
  // Huber and Tukey iterations together (the least-squares start is not
  // counted). The fit usually converges in 10-30.
  int maxIterations = 100;
  // Converged when an iteration moves the fitted flow by less than this
  // (pixels) everywhere on the image (the largest change is at a corner).
  double tolerance = 1e-4;
  // Huber threshold in units of the scale: 1.345 gives 95% efficiency on
  // Gaussian residuals.
  double huberC = 1.345;
  // Tukey rejection point in units of the scale: 4.685 gives 95% efficiency;
  // a residual longer than 4.685 s has no influence at all.
  double tukeyC = 4.685;
  // Floor of the scale estimate (pixels): exactly affine data has s = 0.
  // Float32 rounding of flows up to ~1000 px stays below it.
  double minScale = 1e-4;

  // Throws InvalidArgument naming the offending parameter.
  void validate() const;
};

struct AffineFitResult {
  AffineMotion motion;
  // Robust scale of the inliers' residuals (pixels): median(r) /
  // sqrt(2 ln 2) over the pixels kept by the Tukey stage, i.e. the noise
  // per flow component.
  double scale = 0;
  // Tukey rejection radius used (pixels): tukeyC times the scale of the
  // converged Huber fit (whose median also counts the outliers, so it is
  // larger than tukeyC * scale under contamination).
  double cutoff = 0;
  // Fraction of the valid pixels that the final Tukey weights keep
  // (r < cutoff).
  double inlierFraction = 0;
  std::size_t validPixels = 0;
  int huberIterations = 0;
  int tukeyIterations = 0;
  int iterations() const { return huberIterations + tukeyIterations; }
  // Both stages met the tolerance within maxIterations.
  bool converged = false;
};

// Fits the affine motion to `flow` (2 channels). With a non-empty `valid`
// mask (same size), only its 1-pixels are used, and non-finite flow is
// allowed elsewhere; without one every pixel is used and must be finite.
// Throws InvalidImage for a bad flow or mask, or when the pixels that carry
// weight do not span two dimensions (fewer than 3 or all on one line).
AffineFitResult fitAffineMotion(const Image& flow, const AffineFitParams& params = {},
                                const LabelMask& valid = {});

// The affine field sampled on a width x height grid (2 channels).
Image affineFlow(const AffineMotion& motion, int width, int height);
// flow - affineFlow(motion): the residual (local) motion.
Image subtractAffine(const Image& flow, const AffineMotion& motion);

}  // namespace strand::motion
