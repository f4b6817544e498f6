// The small dense Levenberg–Marquardt both kinematic fits use (a handful of
// parameters, a few hundred residuals), with a central-difference Jacobian.
#pragma once

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

namespace strand::tracking::needle::detail {

// Minimises |residuals(x)|² from x; returns the best x found.
template <class Residuals>
Eigen::VectorXd levenbergMarquardt(const Residuals& residuals, Eigen::VectorXd x, int iterations) {
  Eigen::VectorXd r = residuals(x);
  double cost = r.squaredNorm();
  double lambda = 1e-3;
  const Eigen::Index n = x.size();
  Eigen::MatrixXd J(r.size(), n);
  for (int it = 0; it < iterations; ++it) {
    for (Eigen::Index j = 0; j < n; ++j) {
      const double h = 1e-6 * std::max(1.0, std::abs(x[j]));
      Eigen::VectorXd xp = x, xm = x;
      xp[j] += h;
      xm[j] -= h;
      J.col(j) = (residuals(xp) - residuals(xm)) / (2.0 * h);
    }
    const Eigen::MatrixXd A = J.transpose() * J;
    const Eigen::VectorXd g = J.transpose() * r;
    bool accepted = false;
    Eigen::VectorXd dx;
    for (int tries = 0; tries < 12 && !accepted; ++tries) {
      Eigen::MatrixXd Al = A;
      for (Eigen::Index j = 0; j < n; ++j) Al(j, j) += lambda * (A(j, j) + 1e-9);
      dx = -Al.ldlt().solve(g);
      const Eigen::VectorXd xn = x + dx;
      const Eigen::VectorXd rn = residuals(xn);
      const double cn = rn.squaredNorm();
      if (std::isfinite(cn) && cn <= cost) {
        x = xn;
        r = rn;
        cost = cn;
        lambda = std::max(1e-12, lambda * 0.3);
        accepted = true;
      } else {
        lambda *= 10.0;
      }
    }
    if (!accepted || dx.norm() <= 1e-12 * (1.0 + x.norm())) break;
  }
  return x;
}

}  // namespace strand::tracking::needle::detail
