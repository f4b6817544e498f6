// Knot insertion and removal on the thread model (Jackson 2016, section
// 3.6.5, "Control Point Post Processing": control points are inserted where
// neighbours are far apart "such that the curve does not change shape", and
// pruned where they bunch up). Eigen's spline module has neither.
#pragma once

#include <optional>

#include "strand/tracking/thread_curve.hpp"

namespace strand::tracking {

// Boehm's knot insertion (Piegl & Tiller, The NURBS Book, Eq. 5.15, A5.1):
// one more knot at u and one more control point; the curve is the same
// function of u. u must lie strictly inside (0, 1) and the knot there must
// have multiplicity below 3 (InvalidArgument otherwise).
ThreadCurve insertKnot(const ThreadCurve& curve, double u);

// The result of a knot removal: the curve with one knot and one control
// point fewer, and the largest distance |p_new(u) - p_old(u)| found on a
// dense sampling (mm).
struct KnotRemoval {
  ThreadCurve curve;
  double deviationMm = 0.0;
};

// Tiller's knot removal (The NURBS Book, A5.8, one removal) of the interior
// knot with value u. Returns nullopt when the knot cannot be removed within
// toleranceMm: the control point test of A5.8 fails, or the measured
// deviation exceeds the tolerance. Throws InvalidArgument when u is not an
// interior knot or the curve has only 4 control points.
std::optional<KnotRemoval> removeKnot(const ThreadCurve& curve, double u, double toleranceMm);

// The largest |a(u) - b(u)| over `samples` evenly spaced u in [0, 1].
double maxDeviation(const ThreadCurve& a, const ThreadCurve& b, int samples = 2001);

}  // namespace strand::tracking
