#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <opencv2/imgproc.hpp>
#include <random>
#include <sstream>

#include "needle_ridge_profile.hpp"
#include "strand/error.hpp"
#include "strand/tracking/needle/detection_region.hpp"
#include "strand/tracking/needle/weighted_ransac_detector.hpp"

namespace strand::tracking::needle {
namespace {

constexpr double kDegree = std::numbers::pi / 180.0;
constexpr int kStrata = 4;  // one sample point per quarter of the candidates along the axis
const std::string kName = "ransac";

// A candidate pixel in the reference needle's frame: axial a, lateral b.
struct Candidate {
  double a, b, weight;
};

// b(a) = c0 + c1 t + c2 t² + c3 t³ with t = a / scale (scaled for the
// conditioning of the fit).
struct Cubic {
  Eigen::Vector4d c = Eigen::Vector4d::Zero();
  double scale = 1.0;
  double operator()(double a) const {
    const double t = a / scale;
    return c[0] + t * (c[1] + t * (c[2] + t * c[3]));
  }
  double slope(double a) const {
    const double t = a / scale;
    return (c[1] + t * (2 * c[2] + 3 * t * c[3])) / scale;
  }
};

// Weighted least squares of the cubic through the candidates `picked`;
// false when they do not fix it.
bool fitCubic(const std::vector<Candidate>& all, const std::vector<std::size_t>& picked, double scale,
              Cubic& out) {
  const auto n = static_cast<Eigen::Index>(picked.size());
  if (n < 4) return false;
  Eigen::MatrixXd a(n, 4);
  Eigen::VectorXd rhs(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const Candidate& p = all[picked[static_cast<std::size_t>(i)]];
    const double w = std::sqrt(p.weight), t = p.a / scale;
    a.row(i) << w, w * t, w * t * t, w * t * t * t;
    rhs[i] = w * p.b;
  }
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(a);
  if (qr.rank() < 4) return false;
  out.c = qr.solve(rhs);
  out.scale = scale;
  return out.c.allFinite();
}

std::vector<std::size_t> inliersOf(const std::vector<Candidate>& all, const Cubic& curve, double distance) {
  std::vector<std::size_t> in;
  for (std::size_t i = 0; i < all.size(); ++i)
    if (std::abs(all[i].b - curve(all[i].a)) <= distance) in.push_back(i);
  return in;
}

// w_K: 1 when the curve meets the reference entry, falling with the
// lateral distance d there. The thesis' 1/log|d| is infinite at d = 1 and
// negative below it; 1/log(e + d) keeps its fall-off and stays in (0, 1].
double entryPenalty(const Cubic& curve) {
  return 1.0 / std::log(std::numbers::e + std::abs(curve(0.0)));
}

NeedleDetection fallBack(const NeedleDetection& line, const std::string& why) {
  NeedleDetection d = line;
  d.detector = kName;
  d.fellBack = true;
  d.reason = line.ok ? why : why + "; the line: " + line.reason;
  return d;
}

// [0, 1] by the region's minimum and maximum.
cv::Mat minMaxNormalised(const cv::Mat& m) {
  cv::Mat out;
  cv::normalize(m, out, 0.0, 1.0, cv::NORM_MINMAX, CV_32F);
  return out;
}

}  // namespace

void WeightedRansacOptions::validate() const {
  const auto check = [](bool ok, const char* field, const char* what) {
    require(ok, ErrorCode::InvalidArgument, std::string("ransac option ") + field, what);
  };
  check(std::isfinite(roiMargin) && roiMargin >= 0, "roiMargin", "must be >= 0 px");
  check(medianKernel >= 1 && medianKernel % 2 == 1, "medianKernel", "must be odd and >= 1");
  check(std::isfinite(outlierBand) && outlierBand > 0, "outlierBand", "must be > 0 px");
  check(std::isfinite(tipScale) && tipScale > 0, "tipScale", "must be > 0 px");
  check(std::isfinite(differenceFloor) && differenceFloor >= 0 && differenceFloor <= 1, "differenceFloor",
        "must be in [0, 1]");
  check(topHatSize >= 1, "topHatSize", "must be >= 1 px");
  check(std::isfinite(profileHalfWidth) && profileHalfWidth >= 0, "profileHalfWidth", "must be >= 0 px");
  check(std::isfinite(minContrast) && minContrast >= 0, "minContrast", "must be >= 0 grey levels");
  check(std::isfinite(minTipRun) && minTipRun > 0, "minTipRun", "must be > 0 px");
  check(std::isfinite(shaftFraction) && shaftFraction >= 0 && shaftFraction <= 1, "shaftFraction",
        "must be in [0, 1]");
  check(std::isfinite(crossingHalfLength) && crossingHalfLength > 0, "crossingHalfLength", "must be > 0 px");
  check(std::isfinite(maxRidgeAngleDeg) && maxRidgeAngleDeg > 0 && maxRidgeAngleDeg <= 90, "maxRidgeAngleDeg",
        "must be in (0, 90] degrees");
  check(iterations >= 1, "iterations", "must be >= 1");
  check(std::isfinite(inlierDistance) && inlierDistance > 0, "inlierDistance", "must be > 0 px");
  check(std::isfinite(minLength) && minLength >= 0, "minLength", "must be >= 0 px");
  check(minCandidates >= 4 * kStrata, "minCandidates", "must be >= 16 (four per sampled quarter)");
  check(std::isfinite(maxTipDistance) && maxTipDistance > 0, "maxTipDistance", "must be > 0 px");
  check(std::isfinite(maxEntryDistance) && maxEntryDistance > 0, "maxEntryDistance", "must be > 0 px");
  check(std::isfinite(maxAngleDifferenceDeg) && maxAngleDifferenceDeg > 0 && maxAngleDifferenceDeg < 90,
        "maxAngleDifferenceDeg", "must be in (0, 90) degrees");
}

NeedleDetection detectNeedleWeightedRansac(const cv::Mat& frame, const cv::Mat& previous,
                                           const NeedleLine& reference,
                                           const std::vector<Eigen::Vector2d>& previousShaft,
                                           const NeedleDetection& straightLine,
                                           const WeightedRansacOptions& options) {
  options.validate();
  requireDetectorFrames(frame, previous, kName);
  const cv::Rect roi = detectionRegion(reference, frame.size(), options.roiMargin);
  require(previousShaft.empty() || previousShaft.size() >= 2, ErrorCode::InvalidArgument, kName,
          "the previous shaft needs two points or none");
  if (reference.length < options.minLength) return fallBack(straightLine, "the needle is still short");

  // Candidates: bright and on an edge (Algorithm 1, line 1).
  const cv::Mat region = filteredRegion(frame, roi, options.medianKernel);
  cv::Mat gx, gy, gradient, gradient8;
  cv::Sobel(region, gx, CV_32F, 1, 0, 3);
  cv::Sobel(region, gy, CV_32F, 0, 1, 3);
  cv::magnitude(gx, gy, gradient);
  cv::normalize(gradient, gradient8, 0, 255, cv::NORM_MINMAX, CV_8U);
  const double entryRow = reference.entry.y() - roi.y;
  const cv::Mat bright = options.topHatSize > 1 ? whiteTopHat(region, options.topHatSize) : region;
  const double intensityLevel = otsuBelowEntryRow(bright, entryRow);
  const double gradientLevel = otsuBelowEntryRow(gradient8, entryRow);
  const cv::Mat wI = minMaxNormalised(bright), wG = minMaxNormalised(gradient);
  cv::Mat wD;
  if (!previous.empty()) {
    cv::Mat difference;
    cv::absdiff(region, filteredRegion(previous, roi, options.medianKernel), difference);
    wD = options.differenceFloor + (1.0 - options.differenceFloor) * minMaxNormalised(difference);
  }

  // In the reference frame: a along the reference direction from its entry,
  // b across; outliers are the pixels away from the previous needle
  // (Algorithm 1, line 2).
  const Eigen::Vector2d offset(roi.x, roi.y);
  const Eigen::Vector2d origin = reference.entry - offset;
  const Eigen::Vector2d u = reference.direction(), n(-u.y(), u.x());
  std::vector<Eigen::Vector2d> band = previousShaft;
  if (band.empty())
    band = straightLine.ok && straightLine.shaft.size() >= 2 ? straightLine.shaft
                                                             : std::vector{reference.entry, reference.tip()};
  for (Eigen::Vector2d& p : band) p -= offset;
  std::vector<Candidate> candidates;
  for (int y = std::max(0, static_cast<int>(std::floor(entryRow)) + 1); y < region.rows; ++y)
    for (int x = 0; x < region.cols; ++x) {
      if (bright.at<std::uint8_t>(y, x) < intensityLevel || gradient8.at<std::uint8_t>(y, x) < gradientLevel)
        continue;
      const Eigen::Vector2d p(x, y);
      if (distanceToShaft(band, p) > options.outlierBand) continue;
      const double w = wI.at<float>(y, x) * wG.at<float>(y, x) * (wD.empty() ? 1.0 : wD.at<float>(y, x));
      candidates.push_back({(p - origin).dot(u), (p - origin).dot(n), w});
    }
  if (std::ssize(candidates) < options.minCandidates)
    return fallBack(straightLine, "only " + std::to_string(candidates.size()) + " candidate pixels");
  // w_T: the deeper along the axis, the more weight (the bright tip).
  std::sort(candidates.begin(), candidates.end(),
            [](const Candidate& l, const Candidate& r) { return l.a < r.a; });
  const double deepest = candidates.back().a;
  for (Candidate& c : candidates) c.weight *= std::exp(-(deepest - c.a) / options.tipScale);

  // RANSAC (Algorithm 1, lines 5-12): one random candidate from each
  // quarter along the axis, so every sample spans the needle.
  const double scale = std::max(1.0, reference.length);
  std::mt19937 rng(options.seed);
  const std::size_t quarter = candidates.size() / kStrata;
  Cubic best;
  double bestScore = -1.0;
  std::vector<std::size_t> sample(kStrata);
  for (int it = 0; it < options.iterations; ++it) {
    for (int k = 0; k < kStrata; ++k) {
      const std::size_t lo = static_cast<std::size_t>(k) * quarter;
      const std::size_t hi = k + 1 == kStrata ? candidates.size() - 1 : lo + quarter - 1;
      sample[static_cast<std::size_t>(k)] = std::uniform_int_distribution<std::size_t>(lo, hi)(rng);
    }
    Cubic model;
    if (!fitCubic(candidates, sample, scale, model)) continue;
    double score = 0.0;
    for (const Candidate& c : candidates)
      if (std::abs(c.b - model(c.a)) <= options.inlierDistance) score += c.weight;
    score *= entryPenalty(model);
    if (score > bestScore) {
      bestScore = score;
      best = model;
    }
  }
  if (bestScore <= 0) return fallBack(straightLine, "no curve fits the candidates");
  // The best model refitted to all its inliers, twice.
  std::vector<std::size_t> inliers = inliersOf(candidates, best, options.inlierDistance);
  for (int round = 0; round < 2; ++round) {
    Cubic refit;
    if (!fitCubic(candidates, inliers, scale, refit)) break;
    std::vector<std::size_t> next = inliersOf(candidates, refit, options.inlierDistance);
    if (next.size() < 4) break;
    best = refit;
    inliers = std::move(next);
  }

  // The tip: the furthest inlier along the curve, where the curve still lies
  // on a bright ridge run of at least minTipRun px (tissue past the tip can
  // be near the curve's extension). The entry: where the curve crosses the
  // entry row (Newton from the reference entry).
  const auto point = [&](double a) { return Eigen::Vector2d(origin + a * u + best(a) * n); };
  double lastInlier = candidates[inliers.front()].a, firstInlier = lastInlier;
  for (std::size_t i : inliers) {
    lastInlier = std::max(lastInlier, candidates[i].a);
    firstInlier = std::min(firstInlier, candidates[i].a);
  }
  constexpr double kStep = 0.5;
  const auto ridgeOnCurve = [&](double a, RidgeSample& r) {
    const Eigen::Vector2d tangent = (u + best.slope(a) * n).normalized();
    return ridgeAt(region, point(a), Eigen::Vector2d(-tangent.y(), tangent.x()), options.profileHalfWidth, r);
  };
  const double shaftLevel = options.shaftFraction * medianPeak(ridgeOnCurve, firstInlier, lastInlier);
  double tipA = -std::numeric_limits<double>::infinity(), runStart = 0.0;
  bool inRun = false;
  for (double a = firstInlier; a <= lastInlier + 1e-9; a += kStep) {
    const Eigen::Vector2d tangent = (u + best.slope(a) * n).normalized();
    RidgeSample r;
    if (ridgeOnCurve(a, r) && r.peak >= shaftLevel && r.contrast() >= options.minContrast &&
        !crossesAxis(region, point(a), tangent, options.crossingHalfLength,
                     options.maxRidgeAngleDeg * kDegree, options.minContrast)) {
      if (!inRun) runStart = a;
      inRun = true;
      if (a - runStart + kStep >= options.minTipRun) tipA = a;
    } else {
      inRun = false;
    }
  }
  if (!std::isfinite(tipA)) return fallBack(straightLine, "no inlier on the shaft");
  double entryA = 0.0;
  for (int k = 0; k < 20; ++k) {
    const double f = point(entryA).y() - origin.y();
    const double df = u.y() + best.slope(entryA) * n.y();
    if (std::abs(df) < 1e-9 || !std::isfinite(f)) break;
    entryA -= f / df;
  }
  if (!std::isfinite(entryA) || std::abs(point(entryA).y() - origin.y()) > 0.5) entryA = 0.0;
  const Eigen::Vector2d tip = point(tipA) + offset;
  const Eigen::Vector2d entry(point(entryA).x() + offset.x(), reference.entry.y());
  if (tipA <= entryA) return fallBack(straightLine, "the curve's tip is above its entry");

  // The three tests of §3.1.
  std::ostringstream why;
  const double tipDistance = (tip - reference.tip()).norm();
  const double entryDistance = (entry - reference.entry).norm();
  const double angle = std::atan2(tip.y() - entry.y(), tip.x() - entry.x());
  const double angleDifference = std::abs(wrapAngle(angle - reference.angle)) / kDegree;
  why.precision(3);
  if (tipDistance > options.maxTipDistance)
    why << "tip test: " << tipDistance << " px from the reference (> " << options.maxTipDistance << ")";
  else if (entryDistance > options.maxEntryDistance)
    why << "entry test: " << entryDistance << " px from the reference (> " << options.maxEntryDistance << ")";
  else if (angleDifference > options.maxAngleDifferenceDeg)
    why << "angle test: " << angleDifference << " deg from the reference (> " << options.maxAngleDifferenceDeg
        << ")";
  if (!why.str().empty()) return fallBack(straightLine, why.str());

  NeedleDetection d;
  d.ok = true;
  d.detector = kName;
  d.entry = entry;
  d.tip = tip;
  d.angle = angle;
  const int pieces = std::max(1, static_cast<int>(std::ceil((tipA - entryA) / 4.0)));
  for (int k = 0; k <= pieces; ++k) d.shaft.push_back(point(entryA + (tipA - entryA) * k / pieces) + offset);
  d.shaft.front() = entry;
  d.box = boxAround(d.shaft);
  return d;
}

}  // namespace strand::tracking::needle
