#include "strand/eval/synthetic_thread_cases.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numbers>

#include "strand/error.hpp"
#include "strand/tracking/thread_fit.hpp"

namespace strand::eval {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kDegree = kPi / 180.0;

struct CaseName {
  ThreadCase c;
  const char* name;
};
constexpr CaseName kCases[] = {
    {ThreadCase::Pattern, "pattern"},
    {ThreadCase::PatternPlus15X, "pattern+15x"},
    {ThreadCase::PatternMinus15X, "pattern-15x"},
    {ThreadCase::PatternPlus15Y, "pattern+15y"},
    {ThreadCase::PatternMinus15Y, "pattern-15y"},
    {ThreadCase::Figure8, "figure8"},
    {ThreadCase::Pulled, "pulled"},
    {ThreadCase::Crossing, "crossing"},
    {ThreadCase::Knot, "knot"},
};

double polylineLength(const Eigen::Matrix3Xd& p) {
  double len = 0;
  for (Eigen::Index i = 1; i < p.cols(); ++i) len += (p.col(i) - p.col(i - 1)).norm();
  return len;
}

// The thread model of a densely sampled shape, with about one control point
// per `spacingMm` (the fit's knots follow the sample density).
tracking::ThreadCurve fitShape(const Eigen::Matrix3Xd& dense, double spacingMm) {
  const int controls = std::max(6, static_cast<int>(std::ceil(polylineLength(dense) / spacingMm)) + 3);
  return tracking::fitThreadCurve(dense, controls).curve;
}

// A thread of length L hanging between the points a and b (|b - a| < L):
// a sideways sag h sin(pi x / D) across the chord in the image plane and a
// lift 0.3 h sin(2 pi x / D) towards the cameras, h solved for the length.
Eigen::Matrix3Xd sagShape(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double lengthMm) {
  const double d = (b - a).norm();
  require(d > 0 && d < lengthMm, ErrorCode::Internal, "thread scene",
          "a thread's ends must be closer than its length");
  const Eigen::Vector3d e1 = (b - a) / d;
  const Eigen::Vector3d e2 = Eigen::Vector3d::UnitZ().cross(e1).normalized();
  Eigen::Vector3d e3 = e1.cross(e2);
  if (e3.z() > 0) e3 = -e3;  // towards the cameras
  constexpr int kSamples = 600;
  const auto shape = [&](double h) {
    Eigen::Matrix3Xd p(3, kSamples);
    for (int i = 0; i < kSamples; ++i) {
      const double x = d * i / (kSamples - 1);
      p.col(i) = a + x * e1 + h * std::sin(kPi * x / d) * e2 + 0.3 * h * std::sin(2 * kPi * x / d) * e3;
    }
    return p;
  };
  double lo = 0, hi = lengthMm;
  for (int iter = 0; iter < 60; ++iter) {
    const double mid = 0.5 * (lo + hi);
    (polylineLength(shape(mid)) < lengthMm ? lo : hi) = mid;
  }
  return shape(0.5 * (lo + hi));
}

std::vector<tracking::ThreadCurve> patternShape(double tiltXDeg, double tiltYDeg) {
  constexpr int kSamples = 3000;
  const Eigen::Matrix3d R = (Eigen::AngleAxisd(tiltXDeg * kDegree, Eigen::Vector3d::UnitX()) *
                             Eigen::AngleAxisd(tiltYDeg * kDegree, Eigen::Vector3d::UnitY()))
                                .toRotationMatrix();
  Eigen::Matrix3Xd p(3, kSamples);
  for (int i = 0; i < kSamples; ++i) {
    const double theta = -kPi / 4 + 1.25 * kPi * i / (kSamples - 1);
    const Eigen::Vector2d q = calibrationPatternPoint(theta) - calibrationPatternCentre();
    p.col(i) = kSceneCentre + R * Eigen::Vector3d(q.x(), q.y(), 0);
  }
  return {fitShape(p, 3.0)};
}

// The figure-8 of the moving end: a lemniscate of Gerono, and its arc
// length table so that the end moves at a constant speed.
struct Figure8 {
  static constexpr double kHalfWidth = 20.0;
  static constexpr int kSteps = 20000;
  Eigen::Vector3d centre = kSceneCentre + Eigen::Vector3d(30, 0, -5);
  std::vector<double> cumulative;

  Eigen::Vector3d at(double phi) const {
    return centre + Eigen::Vector3d(kHalfWidth * std::sin(phi), 0.5 * kHalfWidth * std::sin(2 * phi), 0);
  }
  Figure8() {
    cumulative.resize(kSteps + 1);
    cumulative[0] = 0;
    for (int i = 1; i <= kSteps; ++i)
      cumulative[i] = cumulative[i - 1] + (at(2 * kPi * i / kSteps) - at(2 * kPi * (i - 1) / kSteps)).norm();
  }
  Eigen::Vector3d atArcLength(double s) const {
    s = std::fmod(s, cumulative.back());
    const auto it = std::upper_bound(cumulative.begin(), cumulative.end(), s);
    const auto i = std::clamp<std::ptrdiff_t>(it - cumulative.begin() - 1, 0, kSteps - 1);
    const double f = (s - cumulative[i]) / (cumulative[i + 1] - cumulative[i]);
    return at(2 * kPi * (static_cast<double>(i) + f) / kSteps);
  }
};

const Figure8& figure8() {
  static const Figure8 f;
  return f;
}

std::vector<tracking::ThreadCurve> figure8Shape(double t) {
  const Eigen::Vector3d fixedEnd = kSceneCentre + Eigen::Vector3d(-40, 10, 0);
  return {fitShape(sagShape(fixedEnd, figure8MovingEnd(t), kFigure8ThreadMm), 5.0)};
}

std::vector<tracking::ThreadCurve> pulledShape(double t) {
  const Eigen::Vector3d hole = kSceneCentre + Eigen::Vector3d(-50, -12, 10);
  const Eigen::Vector3d direction = Eigen::Vector3d(1, 0.3, 0).normalized();
  // The end moves with the thread: the slack (length - chord) stays 6 mm.
  const double length = pulledLengthMm(t);
  return {fitShape(sagShape(hole, hole + (length - 6.0) * direction, length), 4.0)};
}

std::vector<tracking::ThreadCurve> crossingShape(double t) {
  constexpr int kSamples = 600;
  const auto thread = [&](double angleDeg, double halfLength, double wave, double liftAtCrossing) {
    const Eigen::Vector3d d(std::cos(angleDeg * kDegree), std::sin(angleDeg * kDegree), 0);
    const Eigen::Vector3d n(-d.y(), d.x(), 0);
    Eigen::Matrix3Xd p(3, kSamples);
    for (int i = 0; i < kSamples; ++i) {
      const double s = -halfLength + 2 * halfLength * i / (kSamples - 1);
      p.col(i) = kSceneCentre + s * d + wave * std::sin(kPi * s / halfLength) * n +
                 Eigen::Vector3d(0, 0, 5.0 - liftAtCrossing * std::exp(-(s / 12) * (s / 12)));
    }
    return fitShape(p, 5.0);
  };
  // Both pass over the scene centre: the second 3 mm nearer the cameras there.
  return {thread(24.0, 50.0, 5.0, 0.0), thread(-30.0 + 4.0 * t, 45.0, 4.0, 3.0)};
}

std::vector<tracking::ThreadCurve> knotShape(double t) {
  const double r = std::max(1.5, 3.0 - 0.5 * t);
  // The trefoil (sin u + 2 sin 2u, cos u - 2 cos 2u, -sin 3u), cut open at
  // u = 0 and turned so that its tangent there, (5, 0, -3), lies along x.
  const Eigen::Matrix3d turn =
      Eigen::AngleAxisd(std::atan2(-3.0, 5.0), Eigen::Vector3d::UnitY()).toRotationMatrix();
  const Eigen::Vector3d centre = kSceneCentre + Eigen::Vector3d(0, 0, 5);
  const auto core = [&](double u) {
    return Eigen::Vector3d(centre + r * turn *
                                        Eigen::Vector3d(std::sin(u) + 2 * std::sin(2 * u),
                                                        std::cos(u) - 2 * std::cos(2 * u), -std::sin(3 * u)));
  };
  const auto coreTangent = [&](double u) {
    return Eigen::Vector3d(turn * Eigen::Vector3d(std::cos(u) + 4 * std::cos(2 * u),
                                                  -std::sin(u) + 4 * std::sin(2 * u), -3 * std::cos(3 * u)))
        .normalized();
  };
  constexpr double kCut = 0.4, kTailMm = 35.0, kBend = 0.012;
  constexpr int kCoreSamples = 1200, kTailSamples = 150;
  const double u0 = kCut, u1 = 2 * kPi - kCut;
  // Tails leave the core along its tangents and bend apart (one down, one up).
  const auto tail = [&](double u, double sign, double w) {
    const Eigen::Vector3d tau = coreTangent(u);
    Eigen::Vector3d side = Eigen::Vector3d::UnitZ().cross(tau).normalized();
    if (side.y() * sign < 0) side = -side;
    return Eigen::Vector3d(core(u) + (sign < 0 ? -w : w) * tau + kBend * w * w * side);
  };
  Eigen::Matrix3Xd p(3, 2 * kTailSamples + kCoreSamples);
  Eigen::Index k = 0;
  for (int i = kTailSamples; i >= 1; --i) p.col(k++) = tail(u0, -1, kTailMm * i / kTailSamples);
  for (int i = 0; i < kCoreSamples; ++i) p.col(k++) = core(u0 + (u1 - u0) * i / (kCoreSamples - 1));
  for (int i = 1; i <= kTailSamples; ++i) p.col(k++) = tail(u1, +1, kTailMm * i / kTailSamples);
  return {fitShape(p, 1.2)};
}

}  // namespace

const std::vector<std::string>& threadCaseNames() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> v;
    for (const CaseName& c : kCases) v.emplace_back(c.name);
    return v;
  }();
  return names;
}

const char* toString(ThreadCase c) {
  for (const CaseName& n : kCases)
    if (n.c == c) return n.name;
  return "?";
}

ThreadCase parseThreadCase(std::string_view name) {
  for (const CaseName& c : kCases)
    if (name == c.name) return c.c;
  std::string list;
  for (const std::string& n : threadCaseNames()) list += (list.empty() ? "" : ", ") + n;
  throw Error(ErrorCode::InvalidArgument, "CASE",
              "unknown case '" + std::string(name) + "' (cases: " + list + ")");
}

Eigen::Vector2d calibrationPatternPoint(double theta) {
  const double r = 50.0 * std::sin(1.5 * theta);
  return {95.0 + r * std::cos(theta), 85.0 + r * std::sin(theta)};
}

Eigen::Vector2d calibrationPatternCentre() {
  static const Eigen::Vector2d centre = [] {
    Eigen::Vector2d lo = calibrationPatternPoint(-kPi / 4), hi = lo;
    for (int i = 0; i <= 100000; ++i) {
      const Eigen::Vector2d a = calibrationPatternPoint(-kPi / 4 + 1.25 * kPi * i / 100000);
      lo = lo.cwiseMin(a);
      hi = hi.cwiseMax(a);
    }
    return Eigen::Vector2d(0.5 * (lo + hi));
  }();
  return centre;
}

Eigen::Vector3d figure8MovingEnd(double timeS) {
  return figure8().atArcLength(kFigure8SpeedMmPerS * timeS);
}

double pulledLengthMm(double timeS) {
  constexpr double kTravel = 70.0;
  const double x = std::fmod(kPullSpeedMmPerS * std::max(0.0, timeS), 2 * kTravel);
  return 40.0 + (x <= kTravel ? x : 2 * kTravel - x);
}

std::vector<tracking::ThreadCurve> threadCaseShapes(ThreadCase c, double timeS) {
  require(std::isfinite(timeS) && timeS >= 0, ErrorCode::InvalidArgument, "thread scene",
          "time must be a non-negative number of seconds");
  switch (c) {
    case ThreadCase::Pattern:
      return patternShape(0, 0);
    case ThreadCase::PatternPlus15X:
      return patternShape(15, 0);
    case ThreadCase::PatternMinus15X:
      return patternShape(-15, 0);
    case ThreadCase::PatternPlus15Y:
      return patternShape(0, 15);
    case ThreadCase::PatternMinus15Y:
      return patternShape(0, -15);
    case ThreadCase::Figure8:
      return figure8Shape(timeS);
    case ThreadCase::Pulled:
      return pulledShape(timeS);
    case ThreadCase::Crossing:
      return crossingShape(timeS);
    case ThreadCase::Knot:
      return knotShape(timeS);
  }
  throw Error(ErrorCode::Internal, "thread scene", "unhandled case");
}

}  // namespace strand::eval
