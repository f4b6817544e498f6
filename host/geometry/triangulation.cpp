#include "strand/geometry/triangulation.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <limits>
#include <string>

#include "strand/error.hpp"

namespace strand::geometry {
namespace {

constexpr const char* kCtx = "triangulation";

void checkInputs(std::size_t views, std::size_t points) {
  require(views >= 2, ErrorCode::InvalidArgument, kCtx,
          "needs at least 2 views, got " + std::to_string(views));
  require(views == points, ErrorCode::InvalidArgument, kCtx,
          std::to_string(views) + " views but " + std::to_string(points) + " points");
}

// Sum of squared pixel residuals; false when X is behind a view.
bool reprojection(const std::vector<View>& views, const std::vector<Eigen::Vector2d>& uv,
                  const Eigen::Vector3d& X, double* cost, Eigen::Matrix3d* JtJ, Eigen::Vector3d* Jtr,
                  double* maxDist) {
  *cost = 0;
  if (JtJ) JtJ->setZero();
  if (Jtr) Jtr->setZero();
  if (maxDist) *maxDist = 0;
  for (std::size_t i = 0; i < views.size(); ++i) {
    Eigen::Vector2d p;
    Matrix23d J;
    if (!tryProjectPixel(views[i], X, &p, JtJ ? &J : nullptr)) return false;
    const Eigen::Vector2d r = p - uv[i];
    *cost += r.squaredNorm();
    if (maxDist) *maxDist = std::max(*maxDist, r.norm());
    if (JtJ) {
      *JtJ += J.transpose() * J;
      *Jtr += J.transpose() * r;
    }
  }
  return true;
}

}  // namespace

Eigen::Vector4d triangulateDltHomogeneous(const std::vector<Matrix34d>& P,
                                          const std::vector<Eigen::Vector2d>& uv) {
  checkInputs(P.size(), uv.size());
  Eigen::MatrixXd A(2 * P.size(), 4);
  for (std::size_t i = 0; i < P.size(); ++i) {
    require(P[i].allFinite() && uv[i].allFinite(), ErrorCode::InvalidArgument, kCtx,
            "view " + std::to_string(i) + ": projection matrix or point is not finite");
    A.row(2 * i) = uv[i].x() * P[i].row(2) - P[i].row(0);
    A.row(2 * i + 1) = uv[i].y() * P[i].row(2) - P[i].row(1);
  }
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(A, Eigen::ComputeFullV);
  return svd.matrixV().col(3);
}

Eigen::Vector3d triangulateDlt(const std::vector<Matrix34d>& P, const std::vector<Eigen::Vector2d>& uv) {
  const Eigen::Vector4d X = triangulateDltHomogeneous(P, uv);
  require(std::abs(X(3)) > 1e-12 * X.head<3>().norm(), ErrorCode::InvalidArgument, kCtx,
          "degenerate triangulation: the point is at infinity (parallel rays)");
  return X.head<3>() / X(3);
}

TriangulatedPoint triangulate(const std::vector<View>& views, const std::vector<Eigen::Vector2d>& uv,
                              const TriangulationOptions& options) {
  checkInputs(views.size(), uv.size());
  // Rays in the world frame, for the degeneracy test and the linear start.
  std::vector<Eigen::Vector3d> dirs, centres;
  std::vector<Matrix34d> Pn;
  std::vector<Eigen::Vector2d> xn;
  for (std::size_t i = 0; i < views.size(); ++i) {
    require(uv[i].allFinite(), ErrorCode::InvalidArgument, kCtx,
            "view " + std::to_string(i) + ": point is not finite");
    const Eigen::Vector2d xy = pixelToNormalized(views[i].camera, uv[i]);
    xn.push_back(xy);
    Matrix34d Rt;
    Rt << views[i].pose.R, views[i].pose.t;
    Pn.push_back(Rt);
    dirs.push_back((views[i].pose.R.transpose() * Eigen::Vector3d(xy.x(), xy.y(), 1)).normalized());
    centres.push_back(viewCentre(views[i]));
  }
  TriangulatedPoint out;
  double baseline = 0;
  for (std::size_t i = 0; i < dirs.size(); ++i) {
    for (std::size_t j = i + 1; j < dirs.size(); ++j) {
      out.rayAngle = std::max(out.rayAngle, std::atan2(dirs[i].cross(dirs[j]).norm(), dirs[i].dot(dirs[j])));
      baseline = std::max(baseline, (centres[i] - centres[j]).norm());
    }
  }
  require(baseline > 0, ErrorCode::InvalidArgument, kCtx,
          "degenerate triangulation: all camera centres coincide (zero baseline)");
  require(out.rayAngle >= options.minRayAngle, ErrorCode::InvalidArgument, kCtx,
          "degenerate triangulation: the rays are parallel (largest angle " + std::to_string(out.rayAngle) +
              " rad < " + std::to_string(options.minRayAngle) + ")");

  Eigen::Vector3d X = triangulateDlt(Pn, xn);
  double cost = 0, maxDist = 0;
  Eigen::Matrix3d JtJ;
  Eigen::Vector3d Jtr;
  auto behind = [&](const Eigen::Vector3d& P) {
    for (std::size_t i = 0; i < views.size(); ++i) {
      if (!(depthInView(views[i], P) > 0)) return static_cast<int>(i);
    }
    return -1;
  };
  if (!reprojection(views, uv, X, &cost, &JtJ, &Jtr, &maxDist)) {
    const int v = behind(X);
    require(!options.requireInFront, ErrorCode::InvalidArgument, kCtx,
            "the triangulated point is behind camera " + std::to_string(v) + " (depth " +
                std::to_string(depthInView(views[static_cast<std::size_t>(v)], X)) + ")");
    out.X = X;
    out.rmsReprojection = out.maxReprojection = std::numeric_limits<double>::infinity();
    return out;
  }
  // Levenberg-Marquardt on the 3 coordinates, started from the DLT.
  double mu = 1e-6 * JtJ.diagonal().maxCoeff();
  for (int it = 0; it < options.maxIterations; ++it) {
    out.iterations = it + 1;
    Eigen::Matrix3d A = JtJ;
    A.diagonal().array() += mu;
    const Eigen::Vector3d step = -A.ldlt().solve(Jtr);
    if (!step.allFinite()) break;
    const Eigen::Vector3d Xn = X + step;
    double costN = 0;
    Eigen::Matrix3d JtJn;
    Eigen::Vector3d Jtrn;
    double maxN = 0;
    if (reprojection(views, uv, Xn, &costN, &JtJn, &Jtrn, &maxN) && costN <= cost) {
      X = Xn;
      cost = costN;
      JtJ = JtJn;
      Jtr = Jtrn;
      maxDist = maxN;
      mu *= 0.1;
      if (step.norm() <= options.tolerance * (X.norm() + options.tolerance)) {
        out.converged = true;
        break;
      }
    } else {
      mu = std::max(mu * 10, 1e-12);
      if (step.norm() <= options.tolerance * (X.norm() + options.tolerance)) {
        out.converged = true;
        break;
      }
    }
  }
  if (options.requireInFront) {
    const int v = behind(X);
    require(v < 0, ErrorCode::InvalidArgument, kCtx,
            "the triangulated point is behind camera " + std::to_string(v) +
                " (a false match or a wrong calibration)");
  }
  out.X = X;
  out.rmsReprojection = std::sqrt(cost / (2.0 * static_cast<double>(views.size())));
  out.maxReprojection = maxDist;
  return out;
}

TriangulatedPoint triangulate(const StereoRig& rig, const Eigen::Vector2d& uvLeft,
                              const Eigen::Vector2d& uvRight, const TriangulationOptions& options) {
  return triangulate(std::vector<View>{leftView(rig), rightView(rig)}, {uvLeft, uvRight}, options);
}

Eigen::Matrix3d triangulationCovariance(const std::vector<View>& views, const Eigen::Vector3d& X,
                                        double sigma) {
  require(sigma >= 0 && std::isfinite(sigma), ErrorCode::InvalidArgument, kCtx,
          "sigma must be finite and >= 0");
  Eigen::Matrix3d JtJ = Eigen::Matrix3d::Zero();
  for (const View& v : views) {
    Matrix23d J;
    projectPixel(v, X, &J);
    JtJ += J.transpose() * J;
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(JtJ);
  const Eigen::Vector3d ev = es.eigenvalues();
  require(ev(0) > 1e-12 * ev(2), ErrorCode::InvalidArgument, kCtx,
          "covariance undefined: the views do not constrain the point in every direction (parallel rays)");
  return sigma * sigma * JtJ.inverse();
}

}  // namespace strand::geometry
