#include "strand/tracking/thread_energy.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "strand/error.hpp"

namespace strand::tracking {
namespace {

Eigen::Vector2d perp(const Eigen::Vector2d& t) {
  return {-t.y(), t.x()};
}

// Sub-pixel offset of the extremum of a parabola through (-1, a), (0, b), (1, c).
double parabolaVertex(double a, double b, double c) {
  const double d = a - 2.0 * b + c;
  return std::abs(d) > 1e-12 ? std::clamp(0.5 * (a - c) / d, -0.5, 0.5) : 0.0;
}

}  // namespace

RidgeField::RidgeField(const Image& direction) : image_(&direction) {
  require(!direction.empty() && direction.channels() == 2, ErrorCode::InvalidArgument, "thread energy",
          "the ridge field must be the 2-channel direction image V' = v1 V, got " +
              std::to_string(direction.channels()) + " channel(s) of " + std::to_string(direction.width()) +
              "x" + std::to_string(direction.height()));
}

bool RidgeField::inside(const Eigen::Vector2d& px) const {
  return px.x() >= 0.0 && px.y() >= 0.0 && px.x() <= width() - 1 && px.y() <= height() - 1;
}

Eigen::Vector2d RidgeField::sample(const Eigen::Vector2d& px, const Eigen::Vector2d& reference) const {
  if (!inside(px)) return Eigen::Vector2d::Zero();
  const int x0 = std::min(static_cast<int>(px.x()), std::max(width() - 2, 0));
  const int y0 = std::min(static_cast<int>(px.y()), std::max(height() - 2, 0));
  const double fx = px.x() - x0, fy = px.y() - y0;
  Eigen::Vector2d sum = Eigen::Vector2d::Zero();
  const double w[4] = {(1 - fx) * (1 - fy), fx * (1 - fy), (1 - fx) * fy, fx * fy};
  for (int k = 0; k < 4; ++k) {
    const int x = std::min(x0 + (k & 1), width() - 1), y = std::min(y0 + (k >> 1), height() - 1);
    Eigen::Vector2d v(image_->at(x, y, 0), image_->at(x, y, 1));
    if (v.dot(reference) < 0.0) v = -v;
    sum += w[k] * v;
  }
  return sum;
}

double RidgeField::magnitude(const Eigen::Vector2d& px) const {
  if (!inside(px)) return 0.0;
  const int x0 = std::min(static_cast<int>(px.x()), std::max(width() - 2, 0));
  const int y0 = std::min(static_cast<int>(px.y()), std::max(height() - 2, 0));
  const double fx = px.x() - x0, fy = px.y() - y0;
  auto mag = [&](int x, int y) {
    x = std::min(x, width() - 1);
    y = std::min(y, height() - 1);
    const double a = image_->at(x, y, 0), b = image_->at(x, y, 1);
    return std::sqrt(a * a + b * b);
  };
  return (1 - fx) * (1 - fy) * mag(x0, y0) + fx * (1 - fy) * mag(x0 + 1, y0) +
         (1 - fx) * fy * mag(x0, y0 + 1) + fx * fy * mag(x0 + 1, y0 + 1);
}

double RidgeField::meanMagnitude() const {
  double sum = 0.0;
  const float* d = image_->data();
  const std::size_t n = image_->pixelCount();
  for (std::size_t i = 0; i < n; ++i) {
    const double a = d[2 * i], b = d[2 * i + 1];
    sum += std::sqrt(a * a + b * b);
  }
  return sum / static_cast<double>(n);
}

double pointEnergy(const RidgeField& field, const Eigen::Vector2d& p, const Eigen::Vector2d& t) {
  const Eigen::Vector2d v = field.sample(p, t);
  const double m = v.norm();
  if (m <= 1e-12) return 0.0;
  const double a = t.dot(v);
  return -(a * a) / m;
}

void ForceOptions::validate() const {
  const std::string what = "thread force options";
  require(std::isfinite(gain) && gain > 0.0 && gain <= 2.0, ErrorCode::InvalidArgument, what,
          "gain must be in (0, 2], got " + std::to_string(gain));
  require(std::isfinite(endGain) && endGain >= 0.0 && endGain <= 2.0, ErrorCode::InvalidArgument, what,
          "end gain must be in [0, 2], got " + std::to_string(endGain));
  require(std::isfinite(gradientStepPx) && gradientStepPx > 0.0 && gradientStepPx <= 2.0,
          ErrorCode::InvalidArgument, what,
          "gradient step must be in (0, 2] px, got " + std::to_string(gradientStepPx));
  require(std::isfinite(searchPx) && searchPx >= 1.0 && searchPx <= 64.0, ErrorCode::InvalidArgument, what,
          "search half-length must be in [1, 64] px, got " + std::to_string(searchPx));
  require(std::isfinite(maxStepPx) && maxStepPx > 0.0 && maxStepPx <= searchPx, ErrorCode::InvalidArgument,
          what, "max step must be in (0, search] px, got " + std::to_string(maxStepPx));
}

Eigen::Vector2d normalForce(const RidgeField& field, const Eigen::Vector2d& p, const Eigen::Vector2d& t,
                            const ForceOptions& o) {
  const Eigen::Vector2d n = perp(t);
  const double h = o.gradientStepPx;
  const double e0 = pointEnergy(field, p, t);
  const double ep = pointEnergy(field, p + h * n, t), em = pointEnergy(field, p - h * n, t);
  const double gradient = (ep - em) / (2.0 * h), curvature = (ep - 2.0 * e0 + em) / (h * h);
  double step = 0.0;
  if (curvature > 1e-9 && std::abs(gradient / curvature) <= o.searchPx) {
    step = -gradient / curvature;
  } else {
    // Concave or flat here: search the normal for the lowest energy.
    constexpr double kStep = 0.5;
    const int k = static_cast<int>(std::floor(o.searchPx / kStep));
    double best = e0;
    int bestI = 0;
    for (int i = -k; i <= k; ++i) {
      const double e = pointEnergy(field, p + (i * kStep) * n, t);
      if (e < best || (e == best && std::abs(i) < std::abs(bestI))) best = e, bestI = i;
    }
    if (bestI != 0 && std::abs(bestI) < k) {
      const double a = pointEnergy(field, p + ((bestI - 1) * kStep) * n, t);
      const double c = pointEnergy(field, p + ((bestI + 1) * kStep) * n, t);
      step = (bestI + parabolaVertex(a, best, c)) * kStep;
    } else {
      step = bestI * kStep;
    }
  }
  step = std::clamp(o.gain * step, -o.maxStepPx, o.maxStepPx);
  return step * n;
}

double endEnergy(const RidgeField& field, const Eigen::Vector2d& p, const Eigen::Vector2d& t, double cutoff) {
  const double phi = -pointEnergy(field, p, t) - cutoff;
  return phi * phi;
}

Eigen::Vector2d endForce(const RidgeField& field, const Eigen::Vector2d& p, const Eigen::Vector2d& outward,
                         double cutoff, const ForceOptions& o) {
  // phi(s) = -dE(p + s outward) - V_cl; E_end = phi^2 is least where phi
  // crosses zero: walk from the end (outward while on the thread, inward
  // while off it) to the first crossing, at most maxStepPx.
  auto phi = [&](double s) { return -pointEnergy(field, p + s * outward, outward) - cutoff; };
  constexpr double kStep = 0.25;
  const double phi0 = phi(0.0);
  const double direction = phi0 > 0.0 ? 1.0 : -1.0;
  double previous = phi0, s = 0.0, step = 0.0;
  const int k = static_cast<int>(std::floor(o.maxStepPx / kStep));
  bool crossed = false;
  for (int i = 1; i <= k; ++i) {
    const double si = direction * i * kStep;
    const double value = phi(si);
    if ((value > 0.0) != (phi0 > 0.0)) {
      // Linear interpolation of the crossing between s and si.
      const double f = previous / (previous - value);
      step = s + f * (si - s);
      crossed = true;
      break;
    }
    previous = value;
    s = si;
  }
  if (!crossed) step = direction * k * kStep;
  step = std::clamp(o.endGain * step, -o.maxStepPx, o.maxStepPx);
  return step * outward;
}

std::optional<double> ridgeOffset(const RidgeField& field, const Eigen::Vector2d& p, const Eigen::Vector2d& t,
                                  double searchPx, double minMagnitude) {
  const Eigen::Vector2d n = perp(t);
  constexpr double kStep = 0.25;
  const int k = static_cast<int>(std::floor(searchPx / kStep));
  double best = -1.0;
  int bestI = 0;
  for (int i = -k; i <= k; ++i) {
    const double m = field.magnitude(p + (i * kStep) * n);
    if (m > best || (m == best && std::abs(i) < std::abs(bestI))) best = m, bestI = i;
  }
  if (best < minMagnitude) return std::nullopt;
  double offset = bestI * kStep;
  if (std::abs(bestI) < k) {
    const double a = field.magnitude(p + ((bestI - 1) * kStep) * n);
    const double c = field.magnitude(p + ((bestI + 1) * kStep) * n);
    offset += parabolaVertex(a, best, c) * kStep;
  }
  return offset;
}

}  // namespace strand::tracking
