#include "strand/tracking/thread_knots.hpp"

#include <cmath>
#include <string>
#include <vector>

#include "strand/error.hpp"

namespace strand::tracking {
namespace {

constexpr int p = ThreadCurve::kDegree;

}  // namespace

ThreadCurve insertKnot(const ThreadCurve& curve, double u) {
  require(std::isfinite(u) && u > 0.0 && u < 1.0, ErrorCode::InvalidArgument, "knot insertion",
          "u must lie strictly between 0 and 1, got " + std::to_string(u));
  const Eigen::VectorXd U = curve.knots();
  const Eigen::Matrix3Xd P = curve.controlPoints();
  const Eigen::Index n = P.cols() - 1;
  // k: the span with U[k] <= u < U[k+1]; s: the multiplicity of u.
  Eigen::Index k = p;
  while (k < n && U(k + 1) <= u) ++k;
  int s = 0;
  for (Eigen::Index i = 0; i < U.size(); ++i) s += U(i) == u ? 1 : 0;
  require(s < p, ErrorCode::InvalidArgument, "knot insertion",
          "the knot " + std::to_string(u) + " already has multiplicity 3");
  Eigen::Matrix3Xd Q(3, P.cols() + 1);
  for (Eigen::Index i = 0; i <= k - p; ++i) Q.col(i) = P.col(i);
  for (Eigen::Index i = k - p + 1; i <= k - s; ++i) {
    const double alpha = (u - U(i)) / (U(i + p) - U(i));
    Q.col(i) = alpha * P.col(i) + (1.0 - alpha) * P.col(i - 1);
  }
  for (Eigen::Index i = k - s + 1; i <= n + 1; ++i) Q.col(i) = P.col(i - 1);
  Eigen::VectorXd V(U.size() + 1);
  V.head(k + 1) = U.head(k + 1);
  V(k + 1) = u;
  V.tail(U.size() - k - 1) = U.tail(U.size() - k - 1);
  return ThreadCurve(Q, V);
}

double maxDeviation(const ThreadCurve& a, const ThreadCurve& b, int samples) {
  require(samples >= 2, ErrorCode::InvalidArgument, "curve deviation", "needs at least 2 samples");
  double worst = 0.0;
  for (int i = 0; i < samples; ++i) {
    const double u = static_cast<double>(i) / (samples - 1);
    worst = std::max(worst, (a.point(u) - b.point(u)).norm());
  }
  return worst;
}

std::optional<KnotRemoval> removeKnot(const ThreadCurve& curve, double u, double toleranceMm) {
  require(std::isfinite(toleranceMm) && toleranceMm >= 0.0, ErrorCode::InvalidArgument, "knot removal",
          "tolerance must be a non-negative number of mm");
  const Eigen::VectorXd U = curve.knots();
  const Eigen::Matrix3Xd P = curve.controlPoints();
  const Eigen::Index n = P.cols() - 1;
  require(P.cols() > p + 1, ErrorCode::InvalidArgument, "knot removal",
          "a curve with 4 control points has no interior knot");
  // r: the last index of the knot u; s: its multiplicity.
  Eigen::Index r = -1;
  int s = 0;
  for (Eigen::Index i = p + 1; i <= n; ++i) {
    if (U(i) == u) {
      r = i;
      ++s;
    }
  }
  require(r >= 0 && u > 0.0 && u < 1.0, ErrorCode::InvalidArgument, "knot removal",
          std::to_string(u) + " is not an interior knot of the curve");

  // A5.8 with num = 1 (t = 0): solve for the new control points from both
  // ends towards the middle, then check that the two solutions meet.
  const int ord = p + 1;
  const Eigen::Index first = r - p, last = r - s, off = first - 1;
  std::vector<Eigen::Vector3d> temp(static_cast<std::size_t>(last - off + 2));
  temp[0] = P.col(off);
  temp[static_cast<std::size_t>(last + 1 - off)] = P.col(last + 1);
  Eigen::Index i = first, j = last, ii = 1, jj = last - off;
  while (j - i > 0) {
    const double alfi = (u - U(i)) / (U(i + ord) - U(i));
    const double alfj = (u - U(j)) / (U(j + ord) - U(j));
    temp[static_cast<std::size_t>(ii)] =
        (P.col(i) - (1.0 - alfi) * temp[static_cast<std::size_t>(ii - 1)]) / alfi;
    temp[static_cast<std::size_t>(jj)] =
        (P.col(j) - alfj * temp[static_cast<std::size_t>(jj + 1)]) / (1.0 - alfj);
    ++i;
    ++ii;
    --j;
    --jj;
  }
  double gap = 0.0;
  if (j - i < 0) {
    gap = (temp[static_cast<std::size_t>(ii - 1)] - temp[static_cast<std::size_t>(jj + 1)]).norm();
  } else {
    const double alfi = (u - U(i)) / (U(i + ord) - U(i));
    gap = (P.col(i) - (alfi * temp[static_cast<std::size_t>(ii + 1)] +
                       (1.0 - alfi) * temp[static_cast<std::size_t>(ii - 1)]))
              .norm();
  }
  if (gap > toleranceMm) return std::nullopt;

  Eigen::Matrix3Xd Q = P;
  i = first;
  j = last;
  while (j - i > 0) {
    Q.col(i) = temp[static_cast<std::size_t>(i - off)];
    Q.col(j) = temp[static_cast<std::size_t>(j - off)];
    ++i;
    --j;
  }
  // Drop the control point the removal made redundant (A5.8's final shift,
  // t = 1): index fout = (2r - s - p) / 2.
  const Eigen::Index fout = (2 * r - s - p) / 2;
  Eigen::Matrix3Xd R(3, P.cols() - 1);
  R.leftCols(fout) = Q.leftCols(fout);
  R.rightCols(n - fout) = Q.rightCols(n - fout);
  Eigen::VectorXd V(U.size() - 1);
  V.head(r) = U.head(r);
  V.tail(U.size() - r - 1) = U.tail(U.size() - r - 1);
  KnotRemoval out{ThreadCurve(R, V), 0.0};
  out.deviationMm = maxDeviation(curve, out.curve);
  if (out.deviationMm > toleranceMm) return std::nullopt;
  return out;
}

}  // namespace strand::tracking
