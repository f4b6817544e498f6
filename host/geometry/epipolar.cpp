// Hartley-Sturm optimal correction (Hartley & Zisserman, Algorithm 12.1):
// translate both points to the origin, rotate the epipoles onto the x axis,
// parametrise the pencil of epipolar lines by t and minimise the sum of
// squared point-line distances s(t) over the real roots of its degree-6
// derivative numerator g(t), plus t = 0 and t = infinity.
#include "strand/geometry/epipolar.hpp"

#include <Eigen/Dense>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "strand/error.hpp"

namespace strand::geometry {
namespace {

using Poly = std::vector<double>;  // coefficients, lowest degree first

Poly mul(const Poly& a, const Poly& b) {
  Poly r(a.size() + b.size() - 1, 0.0);
  for (std::size_t i = 0; i < a.size(); ++i)
    for (std::size_t j = 0; j < b.size(); ++j) r[i + j] += a[i] * b[j];
  return r;
}

Poly add(const Poly& a, const Poly& b, double sb) {
  Poly r(std::max(a.size(), b.size()), 0.0);
  for (std::size_t i = 0; i < a.size(); ++i) r[i] += a[i];
  for (std::size_t i = 0; i < b.size(); ++i) r[i] += sb * b[i];
  return r;
}

// Real parts of the roots, from the eigenvalues of the companion matrix.
std::vector<double> rootsRealParts(Poly p) {
  double scale = 0;
  for (double c : p) scale = std::max(scale, std::abs(c));
  // Only exact (rounding-level) zeros are dropped: a tiny leading
  // coefficient is real (a near-rectified rig has f ~ 1e-3 and f^4 ~ 1e-12)
  // and gives a large but genuine root.
  while (p.size() > 1 && std::abs(p.back()) <= 1e-30 * scale) p.pop_back();
  const int n = static_cast<int>(p.size()) - 1;
  std::vector<double> out;
  if (n < 1) return out;
  Eigen::MatrixXd C = Eigen::MatrixXd::Zero(n, n);
  for (int i = 0; i < n; ++i) C(0, i) = -p[n - 1 - i] / p[n];
  for (int i = 1; i < n; ++i) C(i, i - 1) = 1;
  Eigen::EigenSolver<Eigen::MatrixXd> es(C, false);
  if (es.info() != Eigen::Success) return out;
  for (int i = 0; i < n; ++i) {
    const double r = es.eigenvalues()[i].real();
    if (std::isfinite(r)) out.push_back(r);
  }
  return out;
}

// Newton polish of a root: the companion matrix's eigenvalues are good to
// ~1e-10 relative, and the corrected points move linearly with t.
double polishRoot(const Poly& p, double t) {
  for (int it = 0; it < 4; ++it) {
    double v = 0, dv = 0;
    for (std::size_t k = p.size(); k-- > 0;) {
      dv = dv * t + v;
      v = v * t + p[k];
    }
    if (!(dv != 0) || !std::isfinite(v)) break;
    const double tn = t - v / dv;
    if (!std::isfinite(tn)) break;
    double vn = 0;
    for (std::size_t k = p.size(); k-- > 0;) vn = vn * tn + p[k];
    if (std::abs(vn) >= std::abs(v)) break;
    t = tn;
  }
  return t;
}

// Point of line (l0, l1, l2) closest to the origin, homogeneous.
Eigen::Vector3d closestToOrigin(const Eigen::Vector3d& l) {
  return Eigen::Vector3d(-l.x() * l.z(), -l.y() * l.z(), l.x() * l.x() + l.y() * l.y());
}

void requireFinite(const Eigen::Vector2d& p, const char* which) {
  require(p.allFinite(), ErrorCode::InvalidArgument, "epipolar matching",
          std::string(which) + " point is not finite");
}

}  // namespace

Eigen::Matrix3d checkedFundamental(const Eigen::Matrix3d& F) {
  require(F.allFinite(), ErrorCode::InvalidArgument, "fundamental matrix", "F is not finite");
  const double n = F.norm();
  require(n > 0, ErrorCode::InvalidArgument, "fundamental matrix", "F is zero");
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(F / n, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Vector3d s = svd.singularValues();
  require(s(1) / s(0) >= 1e-10, ErrorCode::InvalidArgument, "fundamental matrix",
          "F is singular (rank < 2: sigma2/sigma1 = " + std::to_string(s(1) / s(0)) + ")");
  require(s(2) / s(0) <= 1e-6, ErrorCode::InvalidArgument, "fundamental matrix",
          "F is not a fundamental matrix (rank 3: sigma3/sigma1 = " + std::to_string(s(2) / s(0)) + ")");
  s(2) = 0;
  return svd.matrixU() * s.asDiagonal() * svd.matrixV().transpose();
}

CorrectedMatch correctMatch(const Eigen::Matrix3d& Fin, const Eigen::Vector2d& x1,
                            const Eigen::Vector2d& x2) {
  requireFinite(x1, "left");
  requireFinite(x2, "right");
  const Eigen::Matrix3d F = checkedFundamental(Fin);
  CorrectedMatch m;
  m.left = x1;
  m.right = x2;

  // Move both points to the origin: F' = T2^-T F T1^-1.
  Eigen::Matrix3d T1inv = Eigen::Matrix3d::Identity(), T2inv = Eigen::Matrix3d::Identity();
  T1inv.col(2) << x1, 1;
  T2inv.col(2) << x2, 1;
  Eigen::Matrix3d Fp = T2inv.transpose() * F * T1inv;

  // Epipoles: F' e1 = 0, F'^T e2 = 0, scaled so e_x^2 + e_y^2 = 1.
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(Fp, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Vector3d e1 = svd.matrixV().col(2), e2 = svd.matrixU().col(2);
  const double n1 = std::hypot(e1.x(), e1.y()), n2 = std::hypot(e2.x(), e2.y());
  // A point on its own epipole lies on every epipolar line: the pair
  // already satisfies the constraint and nothing moves.
  if (n1 < 1e-12 || n2 < 1e-12) return m;
  e1 /= n1;
  e2 /= n2;
  Eigen::Matrix3d R1, R2;
  R1 << e1.x(), e1.y(), 0, -e1.y(), e1.x(), 0, 0, 0, 1;
  R2 << e2.x(), e2.y(), 0, -e2.y(), e2.x(), 0, 0, 0, 1;
  Fp = R2 * Fp * R1.transpose();
  const double f1 = e1.z(), f2 = e2.z();
  const double a = Fp(1, 1), b = Fp(1, 2), c = Fp(2, 1), d = Fp(2, 2);

  // g(t) = t ((a t + b)^2 + f2^2 (c t + d)^2)^2 - (a d - b c)(1 + f1^2 t^2)^2 (a t + b)(c t + d).
  const Poly A{b, a}, Cp{d, c};
  const Poly q = add(mul(A, A), mul(Cp, Cp), f2 * f2);
  const Poly tq2 = mul(Poly{0, 1}, mul(q, q));
  const Poly p = mul(Poly{1, 0, f1 * f1}, Poly{1, 0, f1 * f1});
  const Poly g = add(tq2, mul(mul(p, A), Cp), -(a * d - b * c));

  auto cost = [&](double t) {
    const double at = a * t + b, ct = c * t + d;
    const double den = at * at + f2 * f2 * ct * ct;
    if (!(den > 0)) return std::numeric_limits<double>::infinity();
    return t * t / (1 + f1 * f1 * t * t) + ct * ct / den;
  };
  std::vector<double> ts = rootsRealParts(g);
  for (double& t : ts) t = polishRoot(g, t);
  ts.push_back(0.0);
  double bestT = 0, bestCost = std::numeric_limits<double>::infinity();
  for (double t : ts) {
    const double s = cost(t);
    if (s < bestCost) {
      bestCost = s;
      bestT = t;
    }
  }
  // t -> infinity: the lines through the epipoles parallel to the y axis.
  const double denInf = a * a + f2 * f2 * c * c;
  const double costInf = (f1 != 0 ? 1.0 / (f1 * f1) : std::numeric_limits<double>::infinity()) +
                         (denInf > 0 ? c * c / denInf : std::numeric_limits<double>::infinity());
  Eigen::Vector3d l1, l2;
  if (costInf < bestCost) {
    l1 << f1, 0, -1;
    l2 << -f2 * c, a, c;
  } else {
    const double t = bestT;
    l1 << t * f1, 1, -t;
    l2 << -f2 * (c * t + d), a * t + b, c * t + d;
  }
  const Eigen::Vector3d h1 = T1inv * R1.transpose() * closestToOrigin(l1);
  const Eigen::Vector3d h2 = T2inv * R2.transpose() * closestToOrigin(l2);
  require(h1.z() != 0 && h2.z() != 0 && h1.allFinite() && h2.allFinite(), ErrorCode::Internal,
          "epipolar matching", "corrected point at infinity");
  m.left = h1.head<2>() / h1.z();
  m.right = h2.head<2>() / h2.z();
  m.distanceLeft = (m.left - x1).norm();
  m.distanceRight = (m.right - x2).norm();
  m.epipolarError = m.distanceLeft + m.distanceRight;
  m.squaredError = m.distanceLeft * m.distanceLeft + m.distanceRight * m.distanceRight;
  return m;
}

std::vector<CorrectedMatch> correctMatches(const Eigen::Matrix3d& F, const std::vector<Eigen::Vector2d>& left,
                                           const std::vector<Eigen::Vector2d>& right) {
  require(left.size() == right.size(), ErrorCode::InvalidArgument, "epipolar matching",
          "left and right point lists differ in length (" + std::to_string(left.size()) + " vs " +
              std::to_string(right.size()) + ")");
  std::vector<CorrectedMatch> out;
  out.reserve(left.size());
  for (std::size_t i = 0; i < left.size(); ++i) out.push_back(correctMatch(F, left[i], right[i]));
  return out;
}

bool isEpipolarMatch(const Eigen::Matrix3d& F, const Eigen::Vector2d& left, const Eigen::Vector2d& right,
                     double maxError, CorrectedMatch* out) {
  require(maxError >= 0 && std::isfinite(maxError), ErrorCode::InvalidArgument, "epipolar matching",
          "maxError must be finite and >= 0");
  const CorrectedMatch m = correctMatch(F, left, right);
  if (out) *out = m;
  return m.epipolarError <= maxError;
}

Eigen::Vector3d epipolarLineRight(const Eigen::Matrix3d& F, const Eigen::Vector2d& left) {
  const Eigen::Vector3d l = checkedFundamental(F) * left.homogeneous();
  const double n = std::hypot(l.x(), l.y());
  require(n > 0, ErrorCode::InvalidArgument, "epipolar line",
          "the left point is the epipole: its line is undefined");
  return l / n;
}

double sampsonError(const Eigen::Matrix3d& Fin, const Eigen::Vector2d& left, const Eigen::Vector2d& right) {
  const Eigen::Matrix3d F = checkedFundamental(Fin);
  const Eigen::Vector3d x1 = left.homogeneous(), x2 = right.homogeneous();
  const Eigen::Vector3d Fx1 = F * x1, Ftx2 = F.transpose() * x2;
  const double r = x2.dot(Fx1);
  const double den = Fx1.x() * Fx1.x() + Fx1.y() * Fx1.y() + Ftx2.x() * Ftx2.x() + Ftx2.y() * Ftx2.y();
  return den > 0 ? r * r / den : 0.0;
}

}  // namespace strand::geometry
