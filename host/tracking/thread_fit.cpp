#include "strand/tracking/thread_fit.hpp"

#include <Eigen/QR>
#include <cmath>
#include <string>

#include "strand/error.hpp"

namespace strand::tracking {
namespace {

constexpr int p = ThreadCurve::kDegree;

// The Book's Eq. 9.68-9.69: interior knots averaged from the parameters so
// that every knot span holds at least one of them.
Eigen::VectorXd approximationKnots(const Eigen::VectorXd& ubar, int controlCount) {
  const Eigen::Index m = ubar.size() - 1, n = controlCount - 1;
  Eigen::VectorXd U(controlCount + p + 1);
  U.head(p + 1).setZero();
  U.tail(p + 1).setOnes();
  const double d = static_cast<double>(m + 1) / static_cast<double>(n - p + 1);
  for (Eigen::Index j = 1; j <= n - p; ++j) {
    const auto i = static_cast<Eigen::Index>(std::floor(static_cast<double>(j) * d));
    const double alpha = static_cast<double>(j) * d - static_cast<double>(i);
    U(p + j) = (1.0 - alpha) * ubar(i - 1) + alpha * ubar(i);
  }
  return U;
}

}  // namespace

ThreadFit fitThreadCurve(const Eigen::Matrix3Xd& points, int controlCount) {
  const std::string what = "thread curve fit";
  require(controlCount >= p + 1, ErrorCode::InvalidArgument, what,
          "needs at least 4 control points, got " + std::to_string(controlCount));
  require(points.cols() >= controlCount, ErrorCode::InvalidArgument, what,
          std::to_string(points.cols()) + " points cannot fix " + std::to_string(controlCount) +
              " control points (need at least as many points)");
  require(points.allFinite(), ErrorCode::InvalidArgument, what, "points are not finite");
  double total = 0.0;
  for (Eigen::Index k = 1; k < points.cols(); ++k) total += (points.col(k) - points.col(k - 1)).norm();
  require(total > 0.0, ErrorCode::InvalidArgument, what, "all points coincide");

  ThreadCurve::Spline::KnotVectorType chord;
  Eigen::ChordLengths(points, chord);
  const Eigen::VectorXd ubar = chord.transpose().matrix();
  const Eigen::VectorXd U = approximationKnots(ubar, controlCount);
  const ThreadCurve::Spline::KnotVectorType knots = U.transpose().array();

  // Rows: the interior points q_1..q_{m-1}; columns: the interior control
  // points c_1..c_{n-1}; the end control points are q_0 and q_m.
  const Eigen::Index m = points.cols() - 1, n = controlCount - 1;
  Eigen::MatrixXd N = Eigen::MatrixXd::Zero(m + 1, n + 1);
  for (Eigen::Index k = 0; k <= m; ++k) {
    const double u = ubar(k);
    const Eigen::Index span = ThreadCurve::Spline::Span(u, p, knots);
    const auto basis = ThreadCurve::Spline::BasisFunctions(u, p, knots);
    for (int i = 0; i <= p; ++i) N(k, span - p + i) = basis(i);
  }
  Eigen::Matrix3Xd C(3, n + 1);
  C.col(0) = points.col(0);
  C.col(n) = points.col(m);
  {
    const Eigen::MatrixXd A = N.block(1, 1, m - 1, n - 1);
    Eigen::MatrixXd R(m - 1, 3);
    for (Eigen::Index k = 1; k < m; ++k)
      R.row(k - 1) = (points.col(k) - N(k, 0) * points.col(0) - N(k, n) * points.col(m)).transpose();
    const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(A);
    require(qr.rank() == n - 1, ErrorCode::InvalidArgument, what,
            "the points do not determine " + std::to_string(controlCount) +
                " control points (too many coincident points)");
    C.middleCols(1, n - 1) = qr.solve(R).transpose();
  }
  ThreadFit fit{ThreadCurve(C, U), ubar, 0.0, 0.0};
  double sum = 0.0;
  for (Eigen::Index k = 0; k <= m; ++k) {
    const double e = (fit.curve.point(ubar(k)) - points.col(k)).norm();
    sum += e * e;
    fit.maxMm = std::max(fit.maxMm, e);
  }
  fit.rmsMm = std::sqrt(sum / static_cast<double>(m + 1));
  return fit;
}

}  // namespace strand::tracking
