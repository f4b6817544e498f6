// The least-squares thread model of ordered 3-D thread points (Jackson 2016,
// section 3.5: "The NURBS curve is calculated using a least square
// approximation of the generated 3-dimensional points"), after Piegl &
// Tiller, The NURBS Book, section 9.4.1: chord-length parameters (Eigen's
// ChordLengths, Eq. 9.5), knots spread so that every span holds data
// (Eq. 9.68-9.69), the end control points on the first and last point, the
// interior ones by linear least squares (Eq. 9.63-9.67).
#pragma once

#include <Eigen/Core>

#include "strand/tracking/thread_curve.hpp"

namespace strand::tracking {

struct ThreadFit {
  ThreadCurve curve;
  Eigen::VectorXd parameters;  // the chord-length u of every input point
  double rmsMm = 0.0;          // |p(u_k) - q_k| over the points
  double maxMm = 0.0;
};

// Fits `controlCount` control points (at least 4, at most the number of
// points) to the columns of `points`, in order. Throws InvalidArgument when
// the points are too few, not finite, or all coincide.
ThreadFit fitThreadCurve(const Eigen::Matrix3Xd& points, int controlCount);

}  // namespace strand::tracking
