#include "strand/tracking/thread_curve.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <string>

#include "strand/error.hpp"

namespace strand::tracking {
namespace {

constexpr int kPiecesPerSpan = 4;

// 8-point Gauss-Legendre nodes and weights on [-1, 1].
constexpr std::array<double, 8> kNodes{-0.9602898564975363, -0.7966664774136267, -0.5255324099163290,
                                       -0.1834346424956498, 0.1834346424956498,  0.5255324099163290,
                                       0.7966664774136267,  0.9602898564975363};
constexpr std::array<double, 8> kWeights{0.1012285362903763, 0.2223810344533745, 0.3137066458778873,
                                         0.3626837833783620, 0.3626837833783620, 0.3137066458778873,
                                         0.2223810344533745, 0.1012285362903763};

void checkControlPoints(const Eigen::Matrix3Xd& c) {
  require(c.cols() >= ThreadCurve::kDegree + 1, ErrorCode::InvalidArgument, "thread curve",
          "needs at least 4 control points, got " + std::to_string(c.cols()));
  require(c.allFinite(), ErrorCode::InvalidArgument, "thread curve", "control points are not finite");
}

void checkKnots(const Eigen::VectorXd& k, Eigen::Index controls) {
  const std::string what = "thread curve knots";
  const Eigen::Index expected = controls + ThreadCurve::kDegree + 1;
  require(k.size() == expected, ErrorCode::InvalidArgument, what,
          "expected " + std::to_string(expected) + " knots for " + std::to_string(controls) +
              " control points, got " + std::to_string(k.size()));
  require(k.allFinite(), ErrorCode::InvalidArgument, what, "not finite");
  for (int i = 0; i <= ThreadCurve::kDegree; ++i) {
    require(k(i) == 0.0 && k(k.size() - 1 - i) == 1.0, ErrorCode::InvalidArgument, what,
            "must start with four 0s and end with four 1s (a clamped cubic on [0, 1])");
  }
  for (Eigen::Index i = 1; i < k.size(); ++i)
    require(k(i) >= k(i - 1), ErrorCode::InvalidArgument, what, "must not decrease");
  // Interior multiplicity 4 would cut the curve in two.
  for (Eigen::Index i = ThreadCurve::kDegree + 1; i + ThreadCurve::kDegree < k.size() - 1; ++i)
    require(!(k(i) == k(i + ThreadCurve::kDegree) && k(i) > 0.0 && k(i) < 1.0), ErrorCode::InvalidArgument,
            what, "an interior knot of multiplicity 4 would make the curve discontinuous");
}

ThreadCurve::Spline makeSpline(const Eigen::Matrix3Xd& c, const Eigen::VectorXd& k) {
  checkControlPoints(c);
  checkKnots(k, c.cols());
  return ThreadCurve::Spline(ThreadCurve::Spline::KnotVectorType(k.transpose().array()),
                             ThreadCurve::Spline::ControlPointVectorType(c.array()));
}

}  // namespace

ThreadCurve::ThreadCurve(const Eigen::Matrix3Xd& controlPoints)
    : ThreadCurve(controlPoints,
                  uniformKnots(static_cast<int>(std::max<Eigen::Index>(controlPoints.cols(), 4)))) {}

ThreadCurve::ThreadCurve(const Eigen::Matrix3Xd& controlPoints, const Eigen::VectorXd& knots)
    : spline_(makeSpline(controlPoints, knots)) {
  buildArcLengthTable();
}

Eigen::VectorXd ThreadCurve::uniformKnots(int controlCount) {
  require(controlCount >= kDegree + 1, ErrorCode::InvalidArgument, "thread curve",
          "needs at least 4 control points, got " + std::to_string(controlCount));
  Eigen::VectorXd k(controlCount + kDegree + 1);
  const int spans = controlCount - kDegree;
  for (int i = 0; i < k.size(); ++i) {
    const int j = std::clamp(i - kDegree, 0, spans);
    k(i) = static_cast<double>(j) / spans;
  }
  return k;
}

Eigen::Vector3d ThreadCurve::point(double u) const {
  return spline_(std::clamp(u, 0.0, 1.0)).matrix();
}

Eigen::Vector3d ThreadCurve::derivative(double u, int order) const {
  require(order >= 1 && order <= kDegree, ErrorCode::InvalidArgument, "thread curve derivative",
          "order must be 1, 2 or 3, got " + std::to_string(order));
  const auto d = spline_.derivatives(std::clamp(u, 0.0, 1.0), order);
  return d.col(order).matrix();
}

geometry::CurveFrame ThreadCurve::frame(double u) const {
  const auto d = spline_.derivatives(std::clamp(u, 0.0, 1.0), 2);
  geometry::CurveFrame f;
  f.point = d.col(0).matrix();
  const Eigen::Vector3d d1 = d.col(1).matrix(), d2 = d.col(2).matrix();
  require(d1.norm() > 0.0, ErrorCode::InvalidArgument, "thread curve frame",
          "the tangent vanishes at u = " + std::to_string(u) + " (coincident control points)");
  f.tangent = d1.normalized();
  Eigen::Vector3d n = d2 - f.tangent * f.tangent.dot(d2);
  // Straight (or inflecting) here: any perpendicular keeps the frame orthonormal.
  if (n.norm() <= 1e-12 * std::max(1.0, d2.norm())) n = f.tangent.unitOrthogonal();
  f.normal = n.normalized();
  f.binormal = f.tangent.cross(f.normal);
  return f;
}

Eigen::RowVectorXd ThreadCurve::basisRow(double u) const {
  const double uc = std::clamp(u, 0.0, 1.0);
  Eigen::RowVectorXd row = Eigen::RowVectorXd::Zero(controlCount());
  const Eigen::Index span = spline_.span(uc);
  const auto n = spline_.basisFunctions(uc);
  for (int i = 0; i <= kDegree; ++i) row(span - kDegree + i) = n(i);
  return row;
}

double ThreadCurve::pieceLength(double u0, double u1) const {
  const double half = 0.5 * (u1 - u0), mid = 0.5 * (u0 + u1);
  double sum = 0.0;
  for (std::size_t i = 0; i < kNodes.size(); ++i)
    sum += kWeights[i] * spline_.derivatives(mid + half * kNodes[i], 1).col(1).matrix().norm();
  return sum * half;
}

void ThreadCurve::buildArcLengthTable() {
  const auto& k = spline_.knots();
  breaks_ = {0.0};
  cumulative_ = {0.0};
  for (Eigen::Index i = kDegree; i + kDegree + 1 < k.size(); ++i) {
    const double a = k(i), b = k(i + 1);
    if (b <= a) continue;
    for (int p = 1; p <= kPiecesPerSpan; ++p) {
      const double u = p == kPiecesPerSpan ? b : a + (b - a) * p / kPiecesPerSpan;
      cumulative_.push_back(cumulative_.back() + pieceLength(breaks_.back(), u));
      breaks_.push_back(u);
    }
  }
}

double ThreadCurve::arcLength(double u0, double u1) const {
  if (u1 < u0) return -arcLength(u1, u0);
  const auto at = [&](double u) {
    u = std::clamp(u, 0.0, 1.0);
    // The piece [breaks_[j], breaks_[j+1]) that holds u.
    const auto it = std::upper_bound(breaks_.begin(), breaks_.end(), u);
    const std::size_t j =
        std::min<std::size_t>(std::max<std::ptrdiff_t>(it - breaks_.begin() - 1, 0), breaks_.size() - 2);
    return cumulative_[j] + pieceLength(breaks_[j], u);
  };
  return at(u1) - at(u0);
}

double ThreadCurve::parameterAtArcLength(double s) const {
  require(std::isfinite(s), ErrorCode::InvalidArgument, "thread curve", "arc length is not finite");
  if (s <= 0.0) return 0.0;
  if (s >= length()) return 1.0;
  const auto it = std::upper_bound(cumulative_.begin(), cumulative_.end(), s);
  const std::size_t j = std::min<std::size_t>(it - cumulative_.begin() - 1, breaks_.size() - 2);
  double lo = breaks_[j], hi = breaks_[j + 1];
  const double target = s - cumulative_[j];
  // Start from the linear interpolation inside the piece.
  const double pieceLen = cumulative_[j + 1] - cumulative_[j];
  double u = pieceLen > 0 ? lo + (hi - lo) * target / pieceLen : lo;
  for (int iter = 0; iter < 50; ++iter) {
    const double f = pieceLength(breaks_[j], u) - target;
    if (std::fabs(f) <= 1e-12 * std::max(1.0, length())) break;
    if (f > 0)
      hi = u;
    else
      lo = u;
    const double speed = spline_.derivatives(u, 1).col(1).matrix().norm();
    double next = speed > 0 ? u - f / speed : 0.5 * (lo + hi);
    if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
    if (next == u) break;
    u = next;
  }
  return u;
}

std::vector<double> ThreadCurve::parametersEvery(double stepMm) const {
  require(std::isfinite(stepMm) && stepMm > 0.0, ErrorCode::InvalidArgument, "thread curve",
          "sample step must be a positive number of mm, got " + std::to_string(stepMm));
  const double len = length();
  std::vector<double> u;
  const auto count = static_cast<long>(std::floor(len / stepMm));
  u.reserve(static_cast<std::size_t>(count) + 2);
  for (long i = 0; i <= count; ++i) u.push_back(parameterAtArcLength(static_cast<double>(i) * stepMm));
  if (len - static_cast<double>(count) * stepMm > 1e-9 * std::max(1.0, len)) u.push_back(1.0);
  return u;
}

std::vector<double> ThreadCurve::evenlySpacedParameters(int count) const {
  require(count >= 2, ErrorCode::InvalidArgument, "thread curve",
          "evenly spaced parameters need a count of at least 2, got " + std::to_string(count));
  std::vector<double> u(static_cast<std::size_t>(count));
  for (int i = 0; i < count; ++i)
    u[static_cast<std::size_t>(i)] = i == count - 1 ? 1.0 : parameterAtArcLength(length() * i / (count - 1));
  return u;
}

Eigen::MatrixXd ThreadCurve::basisMatrix(std::span<const double> parameters) const {
  Eigen::MatrixXd a(static_cast<Eigen::Index>(parameters.size()), controlCount());
  for (std::size_t j = 0; j < parameters.size(); ++j)
    a.row(static_cast<Eigen::Index>(j)) = basisRow(parameters[j]);
  return a;
}

Eigen::Matrix3Xd ThreadCurve::points(std::span<const double> parameters) const {
  Eigen::Matrix3Xd p(3, static_cast<Eigen::Index>(parameters.size()));
  for (std::size_t j = 0; j < parameters.size(); ++j)
    p.col(static_cast<Eigen::Index>(j)) = point(parameters[j]);
  return p;
}

}  // namespace strand::tracking
