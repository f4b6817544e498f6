#include "strand/geometry/mirror_calibration.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <limits>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <string>

#include "strand/error.hpp"

namespace strand::geometry {
namespace {

constexpr const char* kCtx = "mirror calibration";

void checkInputs(const Intrinsics& camera, const std::vector<Eigen::Vector3d>& pattern,
                 const std::vector<Eigen::Vector2d>& direct, const std::vector<Eigen::Vector2d>& mirrored) {
  validateIntrinsics(camera, "camera");
  require(direct.size() == pattern.size() && mirrored.size() == pattern.size(), ErrorCode::InvalidArgument,
          kCtx,
          std::to_string(pattern.size()) + " pattern points but " + std::to_string(direct.size()) +
              " direct and " + std::to_string(mirrored.size()) + " mirrored detections");
  require(pattern.size() >= 4, ErrorCode::InvalidArgument, kCtx,
          "too few pattern detections: " + std::to_string(pattern.size()) +
              " points (need at least 4 seen both directly "
              "and in the mirror)");
  for (std::size_t i = 0; i < pattern.size(); ++i) {
    require(pattern[i].allFinite() && direct[i].allFinite() && mirrored[i].allFinite(),
            ErrorCode::InvalidArgument, kCtx, "point " + std::to_string(i) + " is not finite");
  }
}

Pose fromCv(const cv::Mat& rvec, const cv::Mat& tvec) {
  cv::Mat R;
  cv::Rodrigues(rvec, R);
  Pose p;
  cv::cv2eigen(R, p.R);
  cv::Mat t;
  tvec.convertTo(t, CV_64F);
  p.t = Eigen::Vector3d(t.at<double>(0), t.at<double>(1), t.at<double>(2));
  return p;
}

// Candidate poses pattern -> camera from one view. A planar pattern far away
// has two nearly equal PnP solutions (IPPE returns both); both are kept.
std::vector<Pose> pnpCandidates(const Intrinsics& camera, const std::vector<Eigen::Vector3d>& pattern,
                                const std::vector<Eigen::Vector2d>& pixels, const char* view) {
  std::vector<cv::Point3d> obj;
  std::vector<cv::Point2d> img;
  bool planar = true;
  for (std::size_t i = 0; i < pattern.size(); ++i) {
    obj.emplace_back(pattern[i].x(), pattern[i].y(), pattern[i].z());
    img.emplace_back(pixels[i].x(), pixels[i].y());
    planar = planar && pattern[i].z() == 0;
  }
  cv::Mat K, D(1, 5, CV_64F, const_cast<double*>(camera.distortion.data()));
  cv::eigen2cv(camera.K, K);
  std::vector<cv::Mat> rvecs, tvecs;
  try {
    cv::solvePnPGeneric(obj, img, K, D, rvecs, tvecs, false,
                        planar ? cv::SOLVEPNP_IPPE : cv::SOLVEPNP_ITERATIVE);
    for (std::size_t k = 0; k < rvecs.size(); ++k) cv::solvePnPRefineLM(obj, img, K, D, rvecs[k], tvecs[k]);
  } catch (const cv::Exception& e) {
    throw Error(ErrorCode::InvalidArgument, kCtx,
                std::string("cannot find the pattern's pose in the ") + view +
                    " view (degenerate points?): " + e.err);
  }
  std::vector<Pose> out;
  for (std::size_t k = 0; k < rvecs.size(); ++k) {
    const Pose p = fromCv(rvecs[k], tvecs[k]);
    bool ok = p.R.allFinite() && p.t.allFinite();
    for (const auto& X : pattern) ok = ok && (p.R * X + p.t).z() > 0;
    if (ok) out.push_back(p);
  }
  require(!out.empty(), ErrorCode::InvalidArgument, kCtx,
          std::string("no valid pose of the pattern in the ") + view + " view (points behind the camera?)");
  return out;
}

// Closed form from the two poses (see header); `spread` is the rms of the
// displacement components across n (0 when the poses are consistent).
MirrorParams mirrorFromPoses(const std::vector<Eigen::Vector3d>& pattern, const Pose& direct,
                             const Pose& mirrorPose, double* spread) {
  // A planar pattern's mirror image is a proper motion of it; a general one
  // needs the pattern reflected in its z = 0 plane first.
  const Eigen::Matrix3d S = Eigen::Vector3d(1, 1, -1).asDiagonal();
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  std::vector<Eigen::Vector3d> X, Xm;
  for (const auto& p : pattern) {
    X.push_back(direct.R * p + direct.t);
    Xm.push_back(mirrorPose.R * (S * p) + mirrorPose.t);
    sum += Xm.back() - X.back();
  }
  require(sum.norm() > 0, ErrorCode::InvalidArgument, kCtx,
          "the mirrored points coincide with the direct ones: no mirror displacement to estimate");
  const Eigen::Vector3d n = sum.normalized();
  double d = 0, perp = 0;
  for (std::size_t i = 0; i < X.size(); ++i) {
    d += n.dot(X[i] + Xm[i]) / 2;
    const Eigen::Vector3d disp = Xm[i] - X[i];
    perp += (disp - n * n.dot(disp)).squaredNorm();
  }
  d /= static_cast<double>(X.size());
  if (spread) *spread = std::sqrt(perp / static_cast<double>(X.size()));
  return mirrorParamsFromPlane(n, d);
}

std::vector<Eigen::Vector3d> reflectedZ(const std::vector<Eigen::Vector3d>& pattern) {
  std::vector<Eigen::Vector3d> out;
  for (const auto& p : pattern) out.emplace_back(p.x(), p.y(), -p.z());
  return out;
}

// Residuals and Jacobian of the problem for state (x, pose). Columns:
// theta, phi, r, then (with pose) rotation increment w and translation.
struct Problem {
  const Intrinsics& camera;
  const std::vector<Eigen::Vector3d>& pattern;
  const std::vector<Eigen::Vector2d>& direct;
  const std::vector<Eigen::Vector2d>& mirrored;
  bool withPose;

  int params() const { return withPose ? 9 : 3; }
  int residuals() const { return static_cast<int>(pattern.size()) * (withPose ? 4 : 2); }

  // False when a point or its mirror image is behind the camera.
  bool evaluate(const MirrorParams& x, const Pose& pose, Eigen::VectorXd* r, Eigen::MatrixXd* J,
                double* ssDirect = nullptr, double* ssMirror = nullptr) const {
    std::array<Eigen::Matrix4d, 3> dG;
    const Eigen::Matrix4d G = mirrorTransform(x, &dG);
    const Eigen::Matrix3d GR = G.topLeftCorner<3, 3>();
    const View real{camera, Pose{}};
    r->resize(residuals());
    if (J) J->setZero(residuals(), params());
    double sd = 0, sm = 0;
    int row = 0;
    for (std::size_t i = 0; i < pattern.size(); ++i) {
      const Eigen::Vector3d RX = pose.R * pattern[i];
      const Eigen::Vector3d Xc = RX + pose.t;
      Eigen::Vector2d uv;
      Matrix23d Jp;
      // Direct view.
      if (!tryProjectPixel(real, Xc, &uv, &Jp)) return false;
      sd += (uv - direct[i]).squaredNorm();
      if (withPose) {
        r->segment<2>(row) = uv - direct[i];
        if (J) {
          J->block<2, 3>(row, 3) = -Jp * skew(RX);
          J->block<2, 3>(row, 6) = Jp;
        }
        row += 2;
      }
      // Mirror view: the camera sees G Xc.
      const Eigen::Vector3d Xm = GR * Xc + G.topRightCorner<3, 1>();
      if (!tryProjectPixel(real, Xm, &uv, &Jp)) return false;
      sm += (uv - mirrored[i]).squaredNorm();
      r->segment<2>(row) = uv - mirrored[i];
      if (J) {
        const Eigen::Vector4d Xh = Xc.homogeneous();
        for (int k = 0; k < 3; ++k)
          J->block<2, 1>(row, k) = Jp * (dG[static_cast<std::size_t>(k)] * Xh).head<3>();
        if (withPose) {
          J->block<2, 3>(row, 3) = -Jp * GR * skew(RX);
          J->block<2, 3>(row, 6) = Jp * GR;
        }
      }
      row += 2;
    }
    if (ssDirect) *ssDirect = sd;
    if (ssMirror) *ssMirror = sm;
    return true;
  }
};

void applyStep(const Eigen::VectorXd& step, MirrorParams* x, Pose* pose) {
  x->theta += step(0);
  x->phi += step(1);
  x->r += step(2);
  if (step.size() == 9) {
    const Eigen::Vector3d w = step.segment<3>(3);
    if (w.norm() > 0) pose->R = Eigen::AngleAxisd(w.norm(), w.normalized()).toRotationMatrix() * pose->R;
    pose->t += step.segment<3>(6);
  }
}

bool smallStep(const Eigen::VectorXd& step, const MirrorParams& x, const Pose& pose, double tol) {
  bool small =
      std::abs(step(0)) <= tol && std::abs(step(1)) <= tol && std::abs(step(2)) <= tol * std::abs(x.r);
  if (step.size() == 9) {
    small = small && step.segment<3>(3).norm() <= tol && step.segment<3>(6).norm() <= tol * pose.t.norm();
  }
  return small;
}

MirrorCalibration solve(const Problem& prob, const MirrorParams& x0, const Pose& pose0,
                        const MirrorCalibrationOptions& o) {
  MirrorCalibration out;
  out.initial = x0;
  MirrorParams x = x0;
  Pose pose = pose0;
  Eigen::VectorXd r;
  Eigen::MatrixXd J;
  require(prob.evaluate(x, pose, &r, &J), ErrorCode::InvalidArgument, kCtx,
          "at the starting mirror, the pattern's mirror image is behind the camera (wrong nominal set-up?)");
  // Conditioning on column-scaled J, so mm and radians compare.
  {
    const Eigen::VectorXd scale = J.colwise().norm().transpose();
    require(scale.minCoeff() > 0, ErrorCode::InvalidArgument, kCtx,
            "ill-conditioned: a parameter has no effect on the residual (degenerate pattern or views)");
    const Eigen::MatrixXd Js = J * scale.cwiseInverse().asDiagonal();
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(Js.transpose() * Js);
    const double cond = es.eigenvalues().maxCoeff() / std::max(es.eigenvalues().minCoeff(), 1e-300);
    out.conditionNumber = cond;
    require(cond <= o.maxConditionNumber, ErrorCode::InvalidArgument, kCtx,
            "ill-conditioned: condition number " + std::to_string(cond) +
                " (the pattern points do not constrain the mirror; collinear or coincident points?)");
  }
  double cost = r.squaredNorm();
  double mu = -1;
  for (int it = 0; it < o.maxIterations; ++it) {
    out.iterations = it + 1;
    const Eigen::MatrixXd A = J.transpose() * J;
    const Eigen::VectorXd g = J.transpose() * r;
    if (o.solver == MirrorSolver::GaussNewton) {
      // Eq. 4.8: x' = x + lambda J^+ (P'_measured - P'_estimated).
      const Eigen::VectorXd step = -o.stepScale * J.completeOrthogonalDecomposition().solve(r);
      MirrorParams xn = x;
      Pose pn = pose;
      applyStep(step, &xn, &pn);
      Eigen::VectorXd rn;
      Eigen::MatrixXd Jn;
      if (!step.allFinite() || !prob.evaluate(xn, pn, &rn, &Jn)) break;
      x = xn;
      pose = pn;
      r = rn;
      J = Jn;
      cost = r.squaredNorm();
      if (smallStep(step, x, pose, o.tolerance)) {
        out.converged = true;
        break;
      }
      continue;
    }
    // Marquardt damping mu diag(A): mu is dimensionless.
    if (mu < 0) mu = 1e-6;
    bool accepted = false;
    while (!accepted) {
      Eigen::MatrixXd Ad = A;
      Ad.diagonal() += mu * A.diagonal();
      const Eigen::VectorXd step = -Ad.ldlt().solve(g);
      MirrorParams xn = x;
      Pose pn = pose;
      applyStep(step, &xn, &pn);
      Eigen::VectorXd rn;
      Eigen::MatrixXd Jn;
      if (step.allFinite() && prob.evaluate(xn, pn, &rn, &Jn) && rn.squaredNorm() <= cost) {
        const bool small = smallStep(step, xn, pn, o.tolerance);
        x = xn;
        pose = pn;
        r = rn;
        J = Jn;
        cost = r.squaredNorm();
        mu = std::max(mu / 10, 1e-12);
        accepted = true;
        if (small) out.converged = true;
      } else {
        mu *= 10;
        // No step lowers the cost any more: x is a minimum to rounding.
        if (mu > 1e12) {
          out.converged = true;
          break;
        }
      }
    }
    if (out.converged) break;
  }
  double sd = 0, sm = 0;
  Pose finalPose = pose;
  Eigen::VectorXd rFull;
  const Problem full{prob.camera, prob.pattern, prob.direct, prob.mirrored, true};
  full.evaluate(x, finalPose, &rFull, nullptr, &sd, &sm);
  const double n = static_cast<double>(prob.pattern.size());
  out.rmsDirect = std::sqrt(sd / (2 * n));
  out.rmsMirror = std::sqrt(sm / (2 * n));
  out.rms = std::sqrt(cost / prob.residuals());
  const int dof = prob.residuals() - prob.params();
  if (dof > 0) {
    const Eigen::MatrixXd A = J.transpose() * J;
    const Eigen::MatrixXd cov = (cost / dof) * A.inverse();
    for (int k = 0; k < 3; ++k) out.stdDev(k) = std::sqrt(std::max(cov(k, k), 0.0));
  }
  out.params = mirrorParamsFromPlane(mirrorNormal(x), x.r);
  out.normal = mirrorNormal(out.params);
  out.distance = out.params.r;
  out.G = mirrorTransform(out.params);
  out.patternPose = pose;
  return out;
}

// Candidates that reach the same minimum (to rounding) are told apart by
// convergence, then by iterations, so the report describes the cleanest run.
bool better(const MirrorCalibration& a, const MirrorCalibration& b) {
  if (a.rms < b.rms * (1 - 1e-9)) return true;
  if (b.rms < a.rms * (1 - 1e-9)) return false;
  if (a.converged != b.converged) return a.converged;
  return a.iterations < b.iterations;
}

}  // namespace

MirrorParams estimateMirror(const Intrinsics& camera, const std::vector<Eigen::Vector3d>& pattern,
                            const std::vector<Eigen::Vector2d>& direct,
                            const std::vector<Eigen::Vector2d>& mirrored) {
  checkInputs(camera, pattern, direct, mirrored);
  const auto dPoses = pnpCandidates(camera, pattern, direct, "direct");
  const auto mPoses = pnpCandidates(camera, reflectedZ(pattern), mirrored, "mirror");
  MirrorParams best;
  double bestSpread = std::numeric_limits<double>::infinity();
  for (const auto& dp : dPoses) {
    for (const auto& mp : mPoses) {
      double spread = 0;
      const MirrorParams x = mirrorFromPoses(pattern, dp, mp, &spread);
      if (spread < bestSpread) {
        bestSpread = spread;
        best = x;
      }
    }
  }
  return best;
}

MirrorCalibration calibrateMirror(const Intrinsics& camera, const std::vector<Eigen::Vector3d>& pattern,
                                  const std::vector<Eigen::Vector2d>& direct,
                                  const std::vector<Eigen::Vector2d>& mirrored,
                                  const std::optional<MirrorParams>& initial,
                                  const MirrorCalibrationOptions& o) {
  checkInputs(camera, pattern, direct, mirrored);
  require(o.maxIterations > 0, ErrorCode::InvalidArgument, kCtx, "maxIterations must be > 0");
  require(o.stepScale > 0 && o.stepScale <= 1, ErrorCode::InvalidArgument, kCtx,
          "step scale must be in (0, 1]");
  require(o.tolerance > 0 && o.maxConditionNumber > 1, ErrorCode::InvalidArgument, kCtx,
          "tolerance must be > 0 and maxConditionNumber > 1");
  if (initial) {
    require(std::isfinite(initial->theta) && std::isfinite(initial->phi) && initial->r > 0 &&
                std::isfinite(initial->r),
            ErrorCode::InvalidArgument, kCtx, "nominal mirror must be finite with r > 0");
  }
  const Problem prob{camera, pattern, direct, mirrored, o.refinePose};
  const auto dPoses = pnpCandidates(camera, pattern, direct, "direct");
  std::vector<Pose> mPoses;
  if (!initial) mPoses = pnpCandidates(camera, reflectedZ(pattern), mirrored, "mirror");
  std::optional<MirrorCalibration> best;
  std::optional<Error> firstError;
  for (const auto& dp : dPoses) {
    std::vector<MirrorParams> starts;
    if (initial) {
      starts.push_back(*initial);
    } else {
      for (const auto& mp : mPoses) starts.push_back(mirrorFromPoses(pattern, dp, mp, nullptr));
    }
    for (const auto& x0 : starts) {
      try {
        MirrorCalibration c = solve(prob, x0, dp, o);
        if (!best || better(c, *best)) best = std::move(c);
      } catch (const Error& e) {
        if (!firstError) firstError = e;
      }
    }
  }
  if (!best) throw *firstError;
  return *best;
}

MirrorCalibration calibrateMirrorFromGrid(const Intrinsics& camera, const PatternSpec& pattern,
                                          const std::vector<Eigen::Vector2d>& direct,
                                          const std::vector<Eigen::Vector2d>& mirrored,
                                          const std::optional<MirrorParams>& initial,
                                          const MirrorCalibrationOptions& options, int* labelling) {
  validatePattern(pattern);
  const auto points = patternPoints(pattern);
  require(direct.size() == points.size() && mirrored.size() == points.size(), ErrorCode::InvalidArgument,
          kCtx,
          "a " + std::to_string(pattern.grid.width) + "x" + std::to_string(pattern.grid.height) +
              " grid has " + std::to_string(points.size()) + " points but " + std::to_string(direct.size()) +
              " direct and " + std::to_string(mirrored.size()) + " mirrored detections were given");
  const auto perms = gridSymmetries(pattern.grid);
  std::optional<MirrorCalibration> best;
  std::optional<Error> firstError;
  for (std::size_t k = 0; k < perms.size(); ++k) {
    std::vector<Eigen::Vector2d> m(points.size());
    for (std::size_t i = 0; i < points.size(); ++i) m[i] = mirrored[static_cast<std::size_t>(perms[k][i])];
    try {
      MirrorCalibration c = calibrateMirror(camera, points, direct, m, initial, options);
      if (!best || better(c, *best)) {
        best = std::move(c);
        if (labelling) *labelling = static_cast<int>(k);
      }
    } catch (const Error& e) {
      if (!firstError) firstError = e;
    }
  }
  if (!best) throw *firstError;
  return *best;
}

}  // namespace strand::geometry
