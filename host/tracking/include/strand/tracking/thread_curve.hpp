// The suture thread model of Jackson 2016, section 3.4: a NURBS curve with
// unit weights (Eq. 3.2), i.e. a clamped cubic B-spline, in millimetres in
// the left camera's frame of the rig. Basis functions, evaluation and
// derivatives come from Eigen's spline module (unsupported/Eigen/Splines);
// this class adds what that module lacks: arc length, the parameter at an
// arc length, samples every so many millimetres, the basis matrix A(u) of
// Eq. 3.12 and the curve's (t, n, b) frame. Knot insertion and removal are
// in thread_knots.hpp, the least-squares fit in thread_fit.hpp
// (docs/thread-tracking.md lists each function and its equation).
//
// Conventions: control points are the columns of a 3 x (n+1) matrix; the
// knot vector has n + 5 entries in [0, 1], the first and last four equal
// (end multiplicity o + 1 = 4, so p(0) = c_0 and p(1) = c_n). A curve is
// immutable: the knot operations return new curves.
#pragma once

#include <Eigen/Core>
#include <span>
#include <unsupported/Eigen/Splines>
#include <vector>

#include "strand/geometry/projection.hpp"

namespace strand::tracking {

class ThreadCurve {
 public:
  static constexpr int kDegree = 3;
  using Spline = Eigen::Spline<double, 3, kDegree>;

  // Uniform interior knots (uniformKnots). At least 4 finite control points;
  // throws InvalidArgument otherwise.
  explicit ThreadCurve(const Eigen::Matrix3Xd& controlPoints);
  // Any clamped, non-decreasing knot vector on [0, 1] with n + 5 entries and
  // interior multiplicities at most 3 (the curve stays continuous); throws
  // InvalidArgument naming what is wrong.
  ThreadCurve(const Eigen::Matrix3Xd& controlPoints, const Eigen::VectorXd& knots);

  // The clamped knot vector with evenly spaced interior knots for
  // `controlCount` control points (0,0,0,0, 1/(n-2), ..., 1,1,1,1).
  static Eigen::VectorXd uniformKnots(int controlCount);

  int controlCount() const { return static_cast<int>(spline_.ctrls().cols()); }
  Eigen::Matrix3Xd controlPoints() const { return spline_.ctrls().matrix(); }
  Eigen::VectorXd knots() const { return spline_.knots().transpose().matrix(); }
  const Spline& spline() const { return spline_; }

  // p(u) of Eq. 3.2 (u is clamped to [0, 1]).
  Eigen::Vector3d point(double u) const;
  // d^k p / du^k for k = 1, 2 or 3.
  Eigen::Vector3d derivative(double u, int order = 1) const;
  // Unit tangent, normal (the part of p'' across the tangent, or any
  // perpendicular where the curve is straight) and binormal t x n.
  geometry::CurveFrame frame(double u) const;
  // N_{i,3}(u) for i = 0..n: one row of A(u).
  Eigen::RowVectorXd basisRow(double u) const;

  // Length of the curve, and of the part between u0 and u1 (negative when
  // u1 < u0), by 8-point Gauss-Legendre quadrature of |p'(u)| on four
  // pieces of every knot span.
  double length() const { return cumulative_.back(); }
  double arcLength(double u0, double u1) const;
  // The u with arcLength(0, u) = s, s clamped to [0, length()] (Newton's
  // method inside the quadrature piece that holds s, bisection as backstop).
  double parameterAtArcLength(double s) const;
  // Parameters at arc lengths 0, step, 2 step, ... and at the end point
  // (the last gap is the remainder, shorter than step unless it is zero).
  std::vector<double> parametersEvery(double stepMm) const;
  // `count` parameters (count >= 2) evenly spaced in arc length, ends included.
  std::vector<double> evenlySpacedParameters(int count) const;

  // A(u) of Eq. 3.12: row j holds N_{i,3}(u_j), i = 0..n, so the points
  // P = A(u) C of Eq. 3.13 are basisMatrix(u) * controlPoints().transpose().
  Eigen::MatrixXd basisMatrix(std::span<const double> parameters) const;
  // p(u_j) as the columns of a 3 x k matrix.
  Eigen::Matrix3Xd points(std::span<const double> parameters) const;
  // Points every stepMm along the curve (parametersEvery), in mm.
  Eigen::Matrix3Xd pointsEvery(double stepMm) const { return points(parametersEvery(stepMm)); }

 private:
  void buildArcLengthTable();
  double pieceLength(double u0, double u1) const;

  Spline spline_;
  // Breakpoints of the quadrature pieces and the arc length at each.
  std::vector<double> breaks_, cumulative_;
};

}  // namespace strand::tracking
