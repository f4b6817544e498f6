#include "strand/tracking/thread_ends.hpp"

#include <Eigen/QR>
#include <algorithm>
#include <cmath>
#include <string>

#include "strand/error.hpp"
#include "strand/tracking/thread_knots.hpp"

namespace strand::tracking {
namespace {

constexpr int p = ThreadCurve::kDegree;

// The curve on [0, u] as a clamped curve on [0, 1]: u inserted up to
// multiplicity 3, the control points and knots up to it kept.
ThreadCurve cutAt(const ThreadCurve& curve, double u) {
  Eigen::VectorXd U = curve.knots();
  // A cut a hair away from a knot would leave a span too short to fit.
  for (Eigen::Index i = p + 1; i < U.size() - p - 1; ++i)
    if (std::abs(U(i) - u) < 1e-9) u = U(i);
  ThreadCurve c = curve;
  for (;;) {
    U = c.knots();
    int s = 0;
    for (Eigen::Index i = 0; i < U.size(); ++i) s += U(i) == u ? 1 : 0;
    if (s >= p) break;
    c = insertKnot(c, u);
  }
  Eigen::Index r = 0;  // the last index of u
  for (Eigen::Index i = 0; i < U.size(); ++i)
    if (U(i) == u) r = i;
  const Eigen::Index controls = r - 2;
  Eigen::VectorXd V(controls + p + 1);
  V.head(r + 1) = U.head(r + 1) / u;
  V(r + 1) = 1.0;
  V.head(p + 1).setZero();
  V.segment(r - p + 1, p + 1).setOnes();
  return ThreadCurve(Eigen::Matrix3Xd(c.controlPoints().leftCols(controls)), V);
}

// The curve continued beyond u = 1 by the polynomial of its last span to
// arc length about `mm` more, the last span stretched to hold it.
ThreadCurve extendEnd(const ThreadCurve& curve, double mm) {
  const Eigen::Vector3d p0 = curve.point(1.0), d1 = curve.derivative(1.0, 1), d2 = curve.derivative(1.0, 2),
                        d3 = curve.derivative(1.0, 3);
  auto continued = [&](double s) { return Eigen::Vector3d(p0 + s * (d1 + s * (d2 / 2.0 + s * d3 / 6.0))); };
  // s for the arc length: |p'| at u = 1 to first order, one correction by
  // the chord of the continuation.
  double s = mm / std::max(d1.norm(), 1e-12);
  const double chord = (continued(s) - p0).norm();
  if (chord > 1e-12) s *= mm / chord;
  const double end = 1.0 + s;
  const Eigen::VectorXd U = curve.knots();
  const Eigen::Matrix3Xd C = curve.controlPoints();
  const Eigen::Index n = C.cols() - 1;
  Eigen::VectorXd V = U;
  V.tail(p + 1).setConstant(end);
  // The last p + 1 control points carry the stretched end; they are the
  // least squares (exact: the continued curve is a spline on these knots)
  // fit to the old curve and its continuation on their support.
  const ThreadCurve::Spline::KnotVectorType knots = V.transpose().array();
  const Eigen::Index first = n - p;
  const double from = V(first);
  constexpr int kSamples = 24;
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(kSamples, p + 1);
  Eigen::MatrixXd B(kSamples, 3);
  for (int k = 0; k < kSamples; ++k) {
    const double u = from + (end - from) * (k + 0.5) / kSamples;
    const Eigen::Vector3d target = u <= 1.0 ? curve.point(u) : continued(u - 1.0);
    const Eigen::Index span = ThreadCurve::Spline::Span(u, p, knots);
    const auto basis = ThreadCurve::Spline::BasisFunctions(u, p, knots);
    Eigen::Vector3d rest = target;
    for (int i = 0; i <= p; ++i) {
      const Eigen::Index j = span - p + i;
      if (j >= first)
        A(k, j - first) = basis(i);
      else
        rest -= basis(i) * C.col(j);
    }
    B.row(k) = rest.transpose();
  }
  Eigen::Matrix3Xd D = C;
  D.rightCols(p + 1) = A.colPivHouseholderQr().solve(B).transpose();
  D.col(n) = continued(s);  // exact: a clamped curve ends on its last control point
  Eigen::VectorXd W = V / end;
  W.tail(p + 1).setOnes();
  return ThreadCurve(D, W);
}

ThreadCurve moveEnd(const ThreadCurve& curve, double mm) {
  if (!(std::abs(mm) > 1e-9)) return curve;
  if (mm > 0.0) return extendEnd(curve, mm);
  const double keep = std::max(curve.length() + mm, 0.25 * curve.length());
  return cutAt(curve, curve.parameterAtArcLength(keep));
}

}  // namespace

EndPosition positionBeyondEnd(const ThreadCurve& curve, bool atStart, double mm) {
  if (mm <= 0.0) {
    const double s = atStart ? -mm : curve.length() + mm;
    const double u = curve.parameterAtArcLength(s);
    return {curve.point(u), curve.derivative(u, 1).normalized()};
  }
  // p(e + sigma) with e the end and sigma signed outward (negative at the start).
  const double e = atStart ? 0.0 : 1.0, sign = atStart ? -1.0 : 1.0;
  const Eigen::Vector3d p0 = curve.point(e), d1 = curve.derivative(e, 1), d2 = curve.derivative(e, 2),
                        d3 = curve.derivative(e, 3);
  double sigma = mm / std::max(d1.norm(), 1e-12);
  auto at = [&](double s) { return Eigen::Vector3d(p0 + s * (d1 + s * (d2 / 2.0 + s * d3 / 6.0))); };
  const double chord = (at(sign * sigma) - p0).norm();
  if (chord > 1e-12) sigma *= mm / chord;
  const double s = sign * sigma;
  const Eigen::Vector3d tangent = d1 + s * (d2 + s * d3 / 2.0);
  return {at(s), tangent.normalized()};
}

ThreadCurve reversed(const ThreadCurve& curve) {
  const Eigen::Matrix3Xd C = curve.controlPoints().rowwise().reverse();
  const Eigen::VectorXd U = curve.knots();
  Eigen::VectorXd V = (1.0 - U.reverse().array()).matrix();
  V.head(p + 1).setZero();
  V.tail(p + 1).setOnes();
  return ThreadCurve(C, V);
}

ThreadCurve moveEnds(const ThreadCurve& curve, double startMm, double endMm) {
  require(std::isfinite(startMm) && std::isfinite(endMm), ErrorCode::InvalidArgument, "thread end move",
          "the end moves must be finite");
  ThreadCurve c = moveEnd(curve, endMm);
  if (std::abs(startMm) > 1e-9) c = reversed(moveEnd(reversed(c), startMm));
  return c;
}

}  // namespace strand::tracking
