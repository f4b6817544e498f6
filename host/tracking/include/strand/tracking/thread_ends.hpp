// Length change of the thread model at its ends (Jackson 2016, section
// 3.6.3-3.6.5: the end-point forces move the ends along the tangent, and the
// control points follow the length). Both moves keep the rest of the curve
// exactly: a shorter curve is the longer one cut at a parameter (the knot
// inserted to multiplicity 3 there, Piegl & Tiller section 5.3), a longer one
// continues the polynomial of its end span beyond the end (the end span is
// stretched). Neither adds a knot, so the control points change in number
// only as the cut passes knots; thread_iteration.cpp inserts and removes
// knots to keep one per mmPerControlPoint.
#pragma once

#include "strand/tracking/thread_curve.hpp"

namespace strand::tracking {

// The curve with its ends moved along it by `startMm` and `endMm` of arc
// length: positive grows (the end span's polynomial continued beyond the
// end), negative shortens (the curve cut there). A shortening is limited so
// that at least a quarter of the curve remains. The parameter stays on
// [0, 1]: the knots are rescaled.
ThreadCurve moveEnds(const ThreadCurve& curve, double startMm, double endMm);

// The point and unit tangent at arc length `mm` outward from an end (the
// start u = 0 when `atStart`, else u = 1): for mm > 0 on the end span's
// polynomial continued beyond the end (where moveEnds would put the new
// end, to first order in the arc length), for mm <= 0 on the curve, -mm
// inside. The tangent points along increasing u.
struct EndPosition {
  Eigen::Vector3d point, tangent;
};
EndPosition positionBeyondEnd(const ThreadCurve& curve, bool atStart, double mm);

// The same curve run the other way: p_new(u) = p(1 - u).
ThreadCurve reversed(const ThreadCurve& curve);

}  // namespace strand::tracking
