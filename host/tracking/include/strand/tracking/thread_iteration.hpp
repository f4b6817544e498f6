// The curve iteration of the thread tracker within one frame (Jackson 2016,
// section 3.6, Eq. 3.12-3.19, and the control point post-processing of
// 3.6.5): the curve is sampled evenly in arc length (A(u), Eq. 3.12-3.14),
// projected into both views, moved in each image by the forces of
// thread_energy.hpp (Eq. 3.15), the two image moves deprojected into one
// 3-D move per sample (Eq. 3.16, geometry::deproject), and the sample moves
// mapped back to control points (Eq. 3.17-3.19, or a regularised least
// squares), until the control points stop moving. The ends also move along
// the tangent (Eq. 3.11), so the length follows the thread, and control
// points are added or dropped (thread_knots.hpp) to keep their spacing.
//
// A tracker calls iterate(curve, leftV', rightV', rig, options) once per
// frame, with the previous frame's (or a predicted) curve.
#pragma once

#include <array>

#include "strand/geometry/camera.hpp"
#include "strand/image.hpp"
#include "strand/tracking/thread_curve.hpp"
#include "strand/tracking/thread_energy.hpp"

namespace strand::tracking {

// How the sample moves dP become control point moves dC.
enum class ControlPointUpdate {
  // Eq. 3.17-3.19: dC = (A^T dP) ./ (A^T 1), the ends moved directly (dc_0 = dp_0).
  Transpose,
  // min |A dC - dP|^2 + lambda |dC|^2 (lambda = regularisation), exact on
  // the curve where A has full column rank, damped where it has not.
  LeastSquares,
};

// How the ends follow the end-point forces (Eq. 3.8-3.9, 3.11).
enum class EndUpdate {
  // The ends move along the curve itself (thread_ends.hpp): the curve is
  // cut or its end spans continued, the rest of its shape kept exactly.
  AlongCurve,
  // The end samples' tangential moves go into the control point fit with
  // the normal moves (the first version: the fit spreads them over the end
  // span, so a coarse curve's ends hardly move).
  ControlPoints,
};

struct ThreadIterationOptions {
  ForceOptions forces;
  ControlPointUpdate update = ControlPointUpdate::LeastSquares;
  double regularisation = 1e-3;  // lambda of LeastSquares, relative to the mean diagonal of A^T A
  // Tikhonov damping of Eq. 3.16's 4x3 least squares, relative to the mean
  // of diag(A^T A): keeps the depth of samples whose thread runs along the
  // epipolar lines (where it is not seen) from jumping on pixel noise.
  double deprojectionDamping = 0.05;
  double sampleSpacingMm = 1.0;  // arc length between the samples of A(u)
  int maxIterations = 50;
  // A step that raises the energy is undone and the gains halved (doubled
  // again, up to 1, after a step that lowers it); below 1/64 the iteration
  // stops, converged: no descent is left at the image's resolution.
  bool backtracking = true;
  double toleranceMm = 0.01;  // stop when no control point moves more than this
  // V_cl of Eq. 3.8 in each view; <= 0: the mean of the foreground (|V| on
  // the starting curve's samples) and background (|V| over the image) means.
  double cutoff = 0.0;
  bool moveEnds = true;  // the end-point forces (length change)
  EndUpdate endUpdate = EndUpdate::AlongCurve;
  // Control points follow the length: one per mmPerControlPoint (at least
  // 4); a knot is inserted in the longest span when there are fewer, one is
  // removed (within knotToleranceMm) when there are more than one too many.
  bool adaptControlPoints = true;
  double mmPerControlPoint = 8.0;
  double knotToleranceMm = 0.05;
  void validate() const;
};

// One view's fit of the curve, on the samples of the final curve.
struct ViewResidual {
  // RMS over the samples that see a ridge of the distance (px, along the
  // image normal) from the projected sample to the ridge centre line: the
  // sub-pixel maximum of |V| within +-forces.searchPx (ridgeOffset).
  double rmsPx = 0.0;
  // The fraction of samples that see a ridge there (|V| >= V_cl); a lost
  // thread sees little.
  double ridgeFraction = 0.0;
  // Eq. 3.5 per unit of curve: the mean of dE over the samples (<= 0).
  double energy = 0.0;
  double cutoff = 0.0;  // the V_cl used
};

struct ThreadIterationResult {
  ThreadCurve curve;
  int iterations = 0;
  bool converged = false;   // stopped by the tolerance or the backtracking floor, not maxIterations
  double lastMoveMm = 0.0;  // the largest control point move of the last iteration
  // The energy descended (Eq. 3.5 per unit of curve, both views, plus Eq.
  // 3.8 at the ends when they move), of the starting and the final curve.
  double startEnergy = 0.0;
  double energy = 0.0;
  std::array<ViewResidual, 2> views;  // left, right
};

// Moves `curve` onto the thread seen in the two direction fields V' (2
// channels each, the size of the rig's images). Throws InvalidArgument for
// fields of the wrong size or channel count, bad options, or a curve that
// leaves the front of a camera.
ThreadIterationResult iterate(const ThreadCurve& curve, const Image& leftDirection,
                              const Image& rightDirection, const geometry::StereoRig& rig,
                              const ThreadIterationOptions& options = {});

// The residual of a curve in one view without iterating (the same measure).
ViewResidual viewResidual(const ThreadCurve& curve, const Image& direction, const geometry::View& view,
                          double cutoff, double searchPx, double sampleSpacingMm = 1.0);

}  // namespace strand::tracking
