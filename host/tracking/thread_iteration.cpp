#include "strand/tracking/thread_iteration.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "strand/error.hpp"
#include "strand/geometry/camera_model.hpp"
#include "strand/geometry/projection.hpp"
#include "strand/tracking/thread_ends.hpp"
#include "strand/tracking/thread_knots.hpp"

namespace strand::tracking {
namespace {

const std::string kWhat = "thread iteration";

std::vector<double> samplesOf(const ThreadCurve& curve, double spacingMm, int atLeast) {
  const int count = std::max({atLeast, 4, static_cast<int>(std::ceil(curve.length() / spacingMm)) + 1});
  return curve.evenlySpacedParameters(count);
}

// The image tangent of a projected frame, unit; nullopt where the tangent
// points along the ray (the curve is seen end-on).
std::optional<Eigen::Vector2d> imageTangent(const geometry::FrameProjection& p) {
  const double n = p.tangent.norm();
  if (!(n > 1e-9)) return std::nullopt;
  return Eigen::Vector2d(p.tangent / n);
}

// V_cl of Eq. 3.8: the mean of the foreground mean (the strongest |V| on
// each sample's normal, i.e. the ridge near the curve) and the background
// mean (|V| over the image).
double autoCutoff(const ThreadCurve& curve, const RidgeField& field, const geometry::View& view,
                  double searchPx, double spacingMm) {
  double sum = 0.0;
  int count = 0;
  for (double u : samplesOf(curve, spacingMm, 0)) {
    const auto p = geometry::tryProjectFrame(view, curve.frame(u));
    if (!p || !field.inside(p->pixel)) continue;
    const auto t = imageTangent(*p);
    if (!t) continue;
    const Eigen::Vector2d n(-t->y(), t->x());
    double best = 0.0;
    for (double s = -searchPx; s <= searchPx; s += 0.5)
      best = std::max(best, field.magnitude(p->pixel + s * n));
    sum += best;
    ++count;
  }
  const double background = field.meanMagnitude();
  return count > 0 ? 0.5 * (sum / count + background) : background;
}

ViewResidual residualOf(const ThreadCurve& curve, const RidgeField& field, const geometry::View& view,
                        double cutoff, double searchPx, double spacingMm) {
  ViewResidual r;
  r.cutoff = cutoff;
  double sum = 0.0, energy = 0.0;
  int found = 0;
  const std::vector<double> us = samplesOf(curve, spacingMm, 0);
  for (double u : us) {
    const auto p = geometry::tryProjectFrame(view, curve.frame(u));
    if (!p) continue;
    const auto t = imageTangent(*p);
    if (!t) continue;
    energy += pointEnergy(field, p->pixel, *t);
    const auto offset = ridgeOffset(field, p->pixel, *t, searchPx, cutoff);
    if (!offset) continue;
    sum += *offset * *offset;
    ++found;
  }
  r.rmsPx = found > 0 ? std::sqrt(sum / found) : std::numeric_limits<double>::infinity();
  r.ridgeFraction = static_cast<double>(found) / static_cast<double>(us.size());
  r.energy = energy / static_cast<double>(us.size());
  return r;
}

// The energy the iteration descends, summed over both views: Eq. 3.5 per
// unit of curve (the mean of dE over the samples) plus, when the ends move,
// E_end of Eq. 3.8 at both ends.
double totalEnergy(const ThreadCurve& curve, const RidgeField* fields, const geometry::View* views,
                   const double* cutoff, bool ends, double spacingMm) {
  const std::vector<double> us = samplesOf(curve, spacingMm, 0);
  double e = 0.0;
  for (std::size_t j = 0; j < us.size(); ++j) {
    const geometry::CurveFrame f = curve.frame(us[j]);
    const bool end = j == 0 || j + 1 == us.size();
    for (int v = 0; v < 2; ++v) {
      const auto p = geometry::tryProjectFrame(views[v], f);
      if (!p) continue;
      const auto t = imageTangent(*p);
      if (!t) continue;
      e += pointEnergy(fields[v], p->pixel, *t) / static_cast<double>(us.size());
      if (end && ends) e += endEnergy(fields[v], p->pixel, *t, cutoff[v]);
    }
  }
  return e;
}

// Eq. 3.8-3.9 along the curve itself (section 3.6.3): phi(s), the mean over
// both views of (-dE - V_cl) / V_cl at the curve's point s mm outward from
// the end (on its continuation beyond the end, or inside it) with the
// curve's own tangent there. E_end = phi^2 is least where phi crosses zero:
// the end moves endGain times the way to the first crossing (outward while
// on the thread, inward while off it), at most maxStepPx in either image.
// Searching the path the end will move on keeps the search and the move
// consistent where the end curves (a straight image line would leave it).
double endMoveAlongCurve(const ThreadCurve& curve, bool atStart, const RidgeField* fields,
                         const geometry::View* views, const double* globalCutoff, const double* background,
                         const ForceOptions& o, double maxMm) {
  auto project = [&](double mm, int v) {
    const EndPosition e = positionBeyondEnd(curve, atStart, mm);
    geometry::CurveFrame f;
    f.point = e.point;
    f.tangent = e.tangent;
    return geometry::tryProjectFrame(views[v], f);
  };
  double pxPerMm = 0.0;
  for (int v = 0; v < 2; ++v)
    if (const auto p = project(0.0, v)) pxPerMm = std::max(pxPerMm, p->tangent.norm());
  if (!(pxPerMm > 1e-9)) return 0.0;
  // V_cl at this end: the mean of the local foreground (the strongest |V|
  // across the curve 4 to 12 px inside the end, past the ridge's own decay
  // at the end) and the background, within [V_cl / 2, V_cl]: the ridge's
  // strength varies along a thread (depth, direction against the epipolar
  // lines, the segmentation's scales), and a global V_cl stops the ends
  // early where it is weaker.
  double cutoff[2] = {globalCutoff[0], globalCutoff[1]};
  for (int v = 0; v < 2; ++v) {
    double sum = 0.0;
    int count = 0;
    for (double px = 4.0; px <= 12.0; px += 1.0) {
      const auto p = project(-px / pxPerMm, v);
      if (!p || !fields[v].inside(p->pixel)) continue;
      const auto t = imageTangent(*p);
      if (!t) continue;
      const Eigen::Vector2d n(-t->y(), t->x());
      double best = 0.0;
      for (double s = -o.searchPx; s <= o.searchPx; s += 0.5)
        best = std::max(best, fields[v].magnitude(p->pixel + s * n));
      sum += best;
      ++count;
    }
    if (count > 0)
      cutoff[v] = std::clamp(0.5 * (sum / count + background[v]), 0.5 * globalCutoff[v], globalCutoff[v]);
  }
  // The curve away from this end (more than kOwnMm along it), projected: a
  // growing end that runs alongside it in both views (within kNearPx, the
  // image tangents within acos(kParallel)) has doubled back onto the thread
  // it belongs to, not found more of it; a crossing meets it at an angle.
  constexpr double kOwnMm = 5.0, kNearPx = 2.0, kParallel = 0.8;
  std::vector<geometry::FrameProjection> rest[2];
  for (double s = kOwnMm; s < curve.length(); s += 0.5)
    for (int v = 0; v < 2; ++v)
      if (const auto p = project(-s, v)) rest[v].push_back(*p);
  auto alongside = [&](const geometry::FrameProjection& p, int v) {
    const auto t = imageTangent(p);
    if (!t) return false;
    for (const geometry::FrameProjection& r : rest[v]) {
      if ((r.pixel - p.pixel).norm() >= kNearPx) continue;
      const auto rt = imageTangent(r);
      if (rt && std::abs(rt->dot(*t)) > kParallel) return true;
    }
    return false;
  };
  // Where the end's tangent turns towards a camera's ray (its image
  // tangent shorter than half the curve's mean in that view), a growth
  // would run in depth, unseen: the end may only shrink there.
  bool mayGrow = true;
  for (int v = 0; v < 2; ++v) {
    double sum = 0.0;
    for (const geometry::FrameProjection& r : rest[v]) sum += r.tangent.norm();
    const auto p = project(0.0, v);
    if (!rest[v].empty() && (!p || p->tangent.norm() < 0.5 * sum / static_cast<double>(rest[v].size())))
      mayGrow = false;
  }
  auto phi = [&](double mm) -> std::optional<double> {
    if (mm > 0.0 && !mayGrow) return -1.0;
    if (mm > 0.0) {
      bool both = true;
      for (int v = 0; v < 2 && both; ++v) {
        const auto p = project(mm, v);
        both = p && alongside(*p, v);
      }
      if (both) return -1.0;
    }
    double sum = 0.0;
    for (int v = 0; v < 2; ++v) {
      const auto p = project(mm, v);
      if (!p || !fields[v].inside(p->pixel)) return std::nullopt;
      const auto t = imageTangent(*p);
      if (!t) return std::nullopt;
      sum += (-pointEnergy(fields[v], p->pixel, *t) - cutoff[v]) / std::max(cutoff[v], 1e-12);
    }
    return 0.5 * sum;
  };
  constexpr double kStepPx = 0.25;
  const double stepMm = kStepPx / pxPerMm;
  const int k = static_cast<int>(std::floor(o.maxStepPx / kStepPx));
  const auto phi0 = phi(0.0);
  if (!phi0) return 0.0;
  const double direction = *phi0 > 0.0 ? 1.0 : -1.0;
  double previous = *phi0, s = 0.0, step = direction * k * stepMm;
  for (int i = 1; i <= k; ++i) {
    const double si = direction * i * stepMm;
    const auto value = phi(si);
    if (!value) {  // out of the image: go no further
      step = s;
      break;
    }
    if ((*value > 0.0) != (*phi0 > 0.0)) {
      step = s + previous / (previous - *value) * (si - s);
      break;
    }
    previous = *value;
    s = si;
  }
  return std::clamp(o.endGain * step, -maxMm, maxMm);
}

// Control point post-processing (section 3.6.5): one knot in or out so
// that the count follows the length.
ThreadCurve adaptControlPoints(const ThreadCurve& curve, const ThreadIterationOptions& o) {
  const int wanted = std::max(4, static_cast<int>(std::lround(curve.length() / o.mmPerControlPoint)));
  const Eigen::VectorXd U = curve.knots();
  if (curve.controlCount() < wanted) {
    // Split the longest span (in arc length) at its parameter midpoint.
    double longest = -1.0, at = 0.5;
    for (Eigen::Index i = ThreadCurve::kDegree; i + 1 < U.size() - ThreadCurve::kDegree; ++i) {
      if (U(i + 1) <= U(i)) continue;
      const double len = curve.arcLength(U(i), U(i + 1));
      if (len > longest) longest = len, at = 0.5 * (U(i) + U(i + 1));
    }
    return insertKnot(curve, at);
  }
  if (curve.controlCount() > wanted + 1) {
    std::optional<KnotRemoval> best;
    for (Eigen::Index i = ThreadCurve::kDegree + 1; i < U.size() - ThreadCurve::kDegree - 1; ++i) {
      if (U(i) == U(i - 1)) continue;
      auto r = removeKnot(curve, U(i), o.knotToleranceMm);
      if (r && (!best || r->deviationMm < best->deviationMm)) best = std::move(r);
    }
    if (best) return best->curve;
  }
  return curve;
}

}  // namespace

void ThreadIterationOptions::validate() const {
  forces.validate();
  require(std::isfinite(deprojectionDamping) && deprojectionDamping >= 0.0 && deprojectionDamping <= 10.0,
          ErrorCode::InvalidArgument, kWhat,
          "deprojection damping must be in [0, 10], got " + std::to_string(deprojectionDamping));
  require(std::isfinite(regularisation) && regularisation >= 0.0 && regularisation <= 1.0,
          ErrorCode::InvalidArgument, kWhat,
          "regularisation must be in [0, 1], got " + std::to_string(regularisation));
  require(std::isfinite(sampleSpacingMm) && sampleSpacingMm >= 0.05 && sampleSpacingMm <= 20.0,
          ErrorCode::InvalidArgument, kWhat,
          "sample spacing must be in [0.05, 20] mm, got " + std::to_string(sampleSpacingMm));
  require(maxIterations >= 1 && maxIterations <= 10000, ErrorCode::InvalidArgument, kWhat,
          "max iterations must be in [1, 10000], got " + std::to_string(maxIterations));
  require(std::isfinite(toleranceMm) && toleranceMm > 0.0, ErrorCode::InvalidArgument, kWhat,
          "tolerance must be > 0 mm, got " + std::to_string(toleranceMm));
  require(std::isfinite(cutoff), ErrorCode::InvalidArgument, kWhat, "cutoff must be finite");
  require(std::isfinite(mmPerControlPoint) && mmPerControlPoint >= 1.0, ErrorCode::InvalidArgument, kWhat,
          "mm per control point must be >= 1, got " + std::to_string(mmPerControlPoint));
  require(std::isfinite(knotToleranceMm) && knotToleranceMm > 0.0, ErrorCode::InvalidArgument, kWhat,
          "knot tolerance must be > 0 mm, got " + std::to_string(knotToleranceMm));
}

ViewResidual viewResidual(const ThreadCurve& curve, const Image& direction, const geometry::View& view,
                          double cutoff, double searchPx, double sampleSpacingMm) {
  const RidgeField field(direction);
  return residualOf(curve, field, view, cutoff, searchPx, sampleSpacingMm);
}

ThreadIterationResult iterate(const ThreadCurve& start, const Image& leftDirection,
                              const Image& rightDirection, const geometry::StereoRig& rig,
                              const ThreadIterationOptions& o) {
  o.validate();
  const RidgeField fields[2] = {RidgeField(leftDirection), RidgeField(rightDirection)};
  const geometry::Intrinsics* cams[2] = {&rig.left, &rig.right};
  for (int v = 0; v < 2; ++v)
    require(fields[v].width() == cams[v]->width && fields[v].height() == cams[v]->height,
            ErrorCode::InvalidImage, kWhat,
            std::string(v == 0 ? "left" : "right") + " field is " + std::to_string(fields[v].width()) + "x" +
                std::to_string(fields[v].height()) + " but the rig's camera is " +
                std::to_string(cams[v]->width) + "x" + std::to_string(cams[v]->height));
  const geometry::View views[2] = {geometry::leftView(rig), geometry::rightView(rig)};
  double cutoff[2];
  for (int v = 0; v < 2; ++v)
    cutoff[v] = o.cutoff > 0.0 ? o.cutoff
                               : autoCutoff(start, fields[v], views[v], o.forces.searchPx, o.sampleSpacingMm);

  const double background[2] = {fields[0].meanMagnitude(), fields[1].meanMagnitude()};
  ThreadIterationResult result{start, 0, false, 0.0, 0.0, 0.0, {}};
  ThreadCurve curve = start;
  double energy = totalEnergy(curve, fields, views, cutoff, o.moveEnds, o.sampleSpacingMm);
  result.startEnergy = energy;
  // Backtracking: a step that raises the energy is undone and the gains
  // halved; at 1/64 of the gains no descent is left to find.
  double scale = 1.0;
  constexpr double kMinScale = 1.0 / 64.0;
  constexpr int kAdaptEvery = 5;
  const bool alongCurve = o.moveEnds && o.endUpdate == EndUpdate::AlongCurve;
  const bool endsInFit = o.moveEnds && o.endUpdate == EndUpdate::ControlPoints;
  bool normalDone = false;  // the backtracking floor: no normal descent left
  while (result.iterations < o.maxIterations) {
    ++result.iterations;
    ForceOptions forces = o.forces;
    forces.gain *= scale;
    forces.endGain *= scale;
    forces.maxStepPx *= scale;
    const std::vector<double> us = samplesOf(curve, o.sampleSpacingMm, 2 * curve.controlCount());
    const Eigen::MatrixXd A = curve.basisMatrix(us);  // Eq. 3.12
    const auto k = static_cast<Eigen::Index>(us.size());
    Eigen::MatrixX3d dP = Eigen::MatrixX3d::Zero(k, 3);
    double endMm[2] = {0.0, 0.0};  // along the curve, outward, at u = 0 and u = 1
    for (Eigen::Index j = 0; j < k; ++j) {
      const geometry::CurveFrame f = curve.frame(us[static_cast<std::size_t>(j)]);  // Eq. 3.13
      geometry::StereoFrameProjection proj;
      try {
        proj = geometry::projectStereo(rig, f);  // Eq. 3.14
      } catch (const Error& e) {
        throw Error(ErrorCode::InvalidArgument, kWhat,
                    "the curve leaves the cameras' view at sample " + std::to_string(j) + ": " + e.what());
      }
      const bool end = j == 0 || j == k - 1;
      Eigen::Vector2d across[2];
      double along[2] = {0.0, 0.0}, tangentPx[2] = {0.0, 0.0};
      bool seen = true;
      for (int v = 0; v < 2; ++v) {
        const geometry::FrameProjection& p = v == 0 ? proj.left : proj.right;
        const auto t = imageTangent(p);
        if (!t || !fields[v].inside(p.pixel)) {
          seen = false;
          break;
        }
        across[v] = normalForce(fields[v], p.pixel, *t, forces);  // Eq. 3.6-3.7, 3.10, 3.15
        tangentPx[v] = p.tangent.norm();
        if (end && o.moveEnds) {  // Eq. 3.8-3.9, 3.11
          const Eigen::Vector2d outward = j == 0 ? Eigen::Vector2d(-*t) : *t;
          // Along the curve the end force is its own line search (to where
          // |V| falls to V_cl), so the backtracking does not scale it.
          along[v] = endForce(fields[v], p.pixel, outward, cutoff[v], alongCurve ? o.forces : forces).dot(*t);
        }
      }
      if (!seen) continue;
      // Eq. 3.16, damped: where the thread runs along the epipolar lines
      // its depth barely shows in either image (A is nearly rank 2), and the
      // plain least squares would turn pixel noise into large depth moves.
      const Eigen::Matrix<double, 4, 3> M = geometry::deprojectionSystem(proj);
      Eigen::Vector4d target;
      target << across[0], across[1];
      Eigen::Matrix3d N = M.transpose() * M;
      N.diagonal().array() += o.deprojectionDamping * N.trace() / 3.0;
      const Eigen::Vector3d c = N.ldlt().solve(M.transpose() * target);
      if (!c.allFinite()) continue;
      // The samples move across the curve by the normal forces (Eq. 3.10 in
      // 3-D: the tangential part alpha t would slide them along it).
      Eigen::Vector3d d = c(1) * f.normal + c(2) * f.binormal;
      // The ends also move along the 3-D tangent by the end forces (Eq.
      // 3.11): alpha t projects to alpha |J t| px along each image tangent;
      // alpha is the least-squares fit of both views' moves, at most
      // maxStepPx in either view.
      if (end && o.moveEnds) {
        const double jt2 = tangentPx[0] * tangentPx[0] + tangentPx[1] * tangentPx[1];
        const double limit = o.forces.maxStepPx / std::max(tangentPx[0], tangentPx[1]);
        const double alpha =
            jt2 > 1e-12 ? std::clamp((along[0] * tangentPx[0] + along[1] * tangentPx[1]) / jt2, -limit, limit)
                        : 0.0;
        if (endsInFit) d += f.tangent * alpha;
      }
      dP.row(j) = d.transpose();
    }

    double move = 0.0;
    bool stepTaken = false;
    if (!normalDone) {
      Eigen::MatrixX3d dC;
      if (o.update == ControlPointUpdate::Transpose) {
        // Eq. 3.17-3.19.
        const Eigen::VectorXd D = A.transpose() * Eigen::VectorXd::Ones(k);
        dC = (A.transpose() * dP).array().colwise() / D.array().max(1e-12);
        dC.row(0) = dP.row(0);
        dC.row(dC.rows() - 1) = dP.row(k - 1);
      } else {
        Eigen::MatrixXd N = A.transpose() * A;
        const double lambda = o.regularisation * N.diagonal().mean();
        N.diagonal().array() += lambda;
        dC = N.ldlt().solve(A.transpose() * dP);
      }
      move = dC.rowwise().norm().maxCoeff();
      ThreadCurve candidate(Eigen::Matrix3Xd(curve.controlPoints() + dC.transpose()), curve.knots());
      const double candidateEnergy =
          totalEnergy(candidate, fields, views, cutoff, o.moveEnds, o.sampleSpacingMm);
      if (o.backtracking && candidateEnergy > energy) {
        scale *= 0.5;
        if (scale < kMinScale) normalDone = true;
      } else {
        curve = std::move(candidate);
        energy = candidateEnergy;
        scale = std::min(1.0, 2.0 * scale);
        stepTaken = true;
      }
    }
    double endMove = 0.0;
    if (alongCurve) {
      // Length change (section 3.6.3): the ends move along the curve, its
      // shape kept (thread_ends.hpp).
      for (int e = 0; e < 2; ++e)
        endMm[e] =
            endMoveAlongCurve(curve, e == 0, fields, views, cutoff, background, o.forces, o.sampleSpacingMm);
      endMove = std::max(std::abs(endMm[0]), std::abs(endMm[1]));
      if (endMove >= 0.1 * o.toleranceMm) {
        curve = moveEnds(curve, endMm[0], endMm[1]);
        energy = totalEnergy(curve, fields, views, cutoff, o.moveEnds, o.sampleSpacingMm);
      }
      // A new piece of curve needs the normal forces again.
      if (endMove >= o.toleranceMm && normalDone) {
        normalDone = false;
        scale = 0.25;
      }
    }
    result.lastMoveMm = std::max(stepTaken ? move : 0.0, endMove);
    const bool endsStill = endMove < o.toleranceMm;
    if ((normalDone || (stepTaken && move < o.toleranceMm)) && endsStill) {
      result.converged = true;
      break;
    }
    // Control point post-processing every few accepted steps (the knot
    // removal's deviation check is the costly part), and once at the end.
    if (o.adaptControlPoints && result.iterations % kAdaptEvery == 0) {
      curve = adaptControlPoints(curve, o);
      energy = totalEnergy(curve, fields, views, cutoff, o.moveEnds, o.sampleSpacingMm);
    }
  }
  if (o.adaptControlPoints) {
    curve = adaptControlPoints(curve, o);
    energy = totalEnergy(curve, fields, views, cutoff, o.moveEnds, o.sampleSpacingMm);
  }
  result.energy = energy;
  result.curve = curve;
  for (int v = 0; v < 2; ++v)
    result.views[static_cast<std::size_t>(v)] =
        residualOf(curve, fields[v], views[v], cutoff[v], o.forces.searchPx, o.sampleSpacingMm);
  return result;
}

}  // namespace strand::tracking
