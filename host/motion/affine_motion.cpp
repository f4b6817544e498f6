// Robust affine fit by IRLS (see affine_motion.hpp for the estimator).
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <vector>

#include "strand/error.hpp"
#include "strand/motion/affine_motion.hpp"

namespace strand::motion {
namespace {

constexpr const char* kWhere = "fitAffineMotion";

// One valid pixel in normalised coordinates (better conditioned normal
// equations than raw pixel coordinates).
struct Sample {
  double xn, yn, u, v;
};

// The affine model in normalised coordinates: u = b[0] + b[1] xn + b[2] yn,
// v = b[3] + b[4] xn + b[5] yn.
using Coeffs = Eigen::Matrix<double, 6, 1>;

Coeffs solveWeighted(const std::vector<Sample>& s, const std::vector<double>& w) {
  // u and v share the design [1 xn yn] and the weights, so the 6x6 normal
  // equations split into two 3x3 systems with one matrix.
  double sw = 0, sx = 0, sy = 0, sxx = 0, sxy = 0, syy = 0, su = 0, sux = 0, suy = 0, sv = 0, svx = 0,
         svy = 0;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const double wi = w[i];
    if (wi <= 0) continue;
    const double wx = wi * s[i].xn, wy = wi * s[i].yn;
    sw += wi;
    sx += wx;
    sy += wy;
    sxx += wx * s[i].xn;
    sxy += wx * s[i].yn;
    syy += wy * s[i].yn;
    su += wi * s[i].u;
    sux += wx * s[i].u;
    suy += wy * s[i].u;
    sv += wi * s[i].v;
    svx += wx * s[i].v;
    svy += wy * s[i].v;
  }
  Eigen::Matrix3d M;
  M << sw, sx, sy, sx, sxx, sxy, sy, sxy, syy;
  const Eigen::Vector3d bu(su, sux, suy), bv(sv, svx, svy);
  // Rank check on the eigenvalues: the weighted pixels must span 2-D.
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(M, Eigen::EigenvaluesOnly);
  const double top = eig.eigenvalues().maxCoeff();
  require(top > 0 && eig.eigenvalues().minCoeff() > 1e-10 * top, ErrorCode::InvalidImage, kWhere,
          "the pixels that carry weight do not span two dimensions (fewer than 3, or all on one line): "
          "no affine motion can be fitted");
  const Eigen::LDLT<Eigen::Matrix3d> ldlt(M);
  Coeffs b;
  b.head<3>() = ldlt.solve(bu);
  b.tail<3>() = ldlt.solve(bv);
  return b;
}

std::vector<double> residualLengths(const std::vector<Sample>& s, const Coeffs& b) {
  std::vector<double> r(s.size());
  for (std::size_t i = 0; i < s.size(); ++i) {
    const double du = s[i].u - (b[0] + b[1] * s[i].xn + b[2] * s[i].yn);
    const double dv = s[i].v - (b[3] + b[4] * s[i].xn + b[5] * s[i].yn);
    r[i] = std::sqrt(du * du + dv * dv);
  }
  return r;
}

// median(r) / sqrt(2 ln 2): for r = |e| with e ~ N(0, s^2 I_2), r is
// Rayleigh(s) and its median is s sqrt(2 ln 2).
double robustScale(std::vector<double> r, double floor) {
  const auto mid = r.begin() + static_cast<std::ptrdiff_t>(r.size() / 2);
  std::nth_element(r.begin(), mid, r.end());
  return std::max(floor, *mid / std::sqrt(2.0 * std::log(2.0)));
}

// Largest change of the fitted flow over the image: an affine difference is
// largest at a corner of the (normalised) image rectangle.
double largestChange(const Coeffs& a, const Coeffs& b, const std::array<Eigen::Vector2d, 4>& corners) {
  const Coeffs d = a - b;
  double m = 0;
  for (const auto& c : corners) {
    m = std::max(m, std::hypot(d[0] + d[1] * c.x() + d[2] * c.y(), d[3] + d[4] * c.x() + d[5] * c.y()));
  }
  return m;
}

}  // namespace

void AffineFitParams::validate() const {
  require(maxIterations >= 1, ErrorCode::InvalidArgument, "AffineFitParams.maxIterations", "must be >= 1");
  require(std::isfinite(tolerance) && tolerance > 0, ErrorCode::InvalidArgument, "AffineFitParams.tolerance",
          "must be a finite number > 0 (pixels)");
  require(std::isfinite(huberC) && huberC > 0, ErrorCode::InvalidArgument, "AffineFitParams.huberC",
          "must be a finite number > 0");
  require(std::isfinite(tukeyC) && tukeyC > 0, ErrorCode::InvalidArgument, "AffineFitParams.tukeyC",
          "must be a finite number > 0");
  require(std::isfinite(minScale) && minScale > 0, ErrorCode::InvalidArgument, "AffineFitParams.minScale",
          "must be a finite number > 0 (pixels)");
}

AffineFitResult fitAffineMotion(const Image& flow, const AffineFitParams& params, const LabelMask& valid) {
  params.validate();
  require(!flow.empty() && flow.width() > 0 && flow.height() > 0, ErrorCode::InvalidImage, kWhere,
          "empty flow");
  require(flow.channels() == 2, ErrorCode::InvalidImage, kWhere,
          "flow must have 2 channels (u, v), got " + std::to_string(flow.channels()));
  const bool masked = !valid.empty();
  require(!masked || (valid.width() == flow.width() && valid.height() == flow.height()),
          ErrorCode::InvalidImage, kWhere,
          "valid-pixel mask is " + std::to_string(valid.width()) + "x" + std::to_string(valid.height()) +
              " but the flow is " + std::to_string(flow.width()) + "x" + std::to_string(flow.height()));

  const int w = flow.width(), h = flow.height();
  const double cx = 0.5 * (w - 1), cy = 0.5 * (h - 1), extent = 0.5 * std::max(w - 1, std::max(h - 1, 1));
  std::vector<Sample> samples;
  samples.reserve(flow.pixelCount());
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      if (masked && !valid.at(x, y)) continue;
      const float u = flow.at(x, y, 0), v = flow.at(x, y, 1);
      require(std::isfinite(u) && std::isfinite(v), ErrorCode::InvalidImage, kWhere,
              "non-finite flow at pixel (" + std::to_string(x) + ", " + std::to_string(y) + ")" +
                  (masked ? " inside the valid mask" : " (mask such pixels out)"));
      samples.push_back({(x - cx) / extent, (y - cy) / extent, u, v});
    }
  }
  require(samples.size() >= 3, ErrorCode::InvalidImage, kWhere,
          "needs at least 3 valid pixels, got " + std::to_string(samples.size()));

  const std::array<Eigen::Vector2d, 4> corners{
      Eigen::Vector2d(-cx / extent, -cy / extent), Eigen::Vector2d(cx / extent, -cy / extent),
      Eigen::Vector2d(-cx / extent, cy / extent), Eigen::Vector2d(cx / extent, cy / extent)};
  AffineFitResult result;
  result.validPixels = samples.size();
  std::vector<double> weights(samples.size(), 1.0);
  Coeffs b = solveWeighted(samples, weights);
  bool huberDone = false, tukeyDone = false;
  double s = params.minScale;
  int it = 0;
  // Huber stage: convex, so it reaches the same optimum from any start.
  while (it < params.maxIterations && !huberDone) {
    const std::vector<double> r = residualLengths(samples, b);
    s = robustScale(r, params.minScale);
    const double c = params.huberC * s;
    for (std::size_t i = 0; i < r.size(); ++i) weights[i] = r[i] <= c ? 1.0 : c / r[i];
    const Coeffs next = solveWeighted(samples, weights);
    huberDone = largestChange(next, b, corners) < params.tolerance;
    b = next;
    ++it;
    ++result.huberIterations;
  }
  // Tukey stage with the scale frozen: IRLS then decreases one fixed
  // objective, and residuals beyond tukeyC * s stop pulling at all.
  const double cut = params.tukeyC * s;
  auto tukeyWeights = [&](const std::vector<double>& r) {
    std::size_t kept = 0;
    for (std::size_t i = 0; i < r.size(); ++i) {
      const double q = r[i] / cut;
      weights[i] = q < 1.0 ? (1.0 - q * q) * (1.0 - q * q) : 0.0;
      kept += q < 1.0;
    }
    return kept;
  };
  while (it < params.maxIterations && !tukeyDone) {
    tukeyWeights(residualLengths(samples, b));
    const Coeffs next = solveWeighted(samples, weights);
    tukeyDone = largestChange(next, b, corners) < params.tolerance;
    b = next;
    ++it;
    ++result.tukeyIterations;
  }
  const std::vector<double> r = residualLengths(samples, b);
  const std::size_t kept = tukeyWeights(r);
  result.inlierFraction = static_cast<double>(kept) / static_cast<double>(samples.size());
  // The frozen scale's median counts the outliers too (30% of them inflate
  // it by a third); the reported scale is re-estimated on the inliers.
  std::vector<double> inlierResiduals;
  inlierResiduals.reserve(kept);
  for (double ri : r)
    if (ri < cut) inlierResiduals.push_back(ri);
  result.scale = inlierResiduals.empty() ? s : robustScale(std::move(inlierResiduals), params.minScale);
  result.cutoff = cut;
  result.converged = huberDone && tukeyDone;

  // Back to pixel coordinates: xn = (x - cx) / extent.
  auto& a = result.motion.a;
  a[1] = b[1] / extent;
  a[2] = b[2] / extent;
  a[0] = b[0] - a[1] * cx - a[2] * cy;
  a[4] = b[4] / extent;
  a[5] = b[5] / extent;
  a[3] = b[3] - a[4] * cx - a[5] * cy;
  return result;
}

Image affineFlow(const AffineMotion& motion, int width, int height) {
  require(width > 0 && height > 0, ErrorCode::InvalidArgument, "affineFlow",
          "width and height must be positive");
  Image out(width, height, 2);
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      const Eigen::Vector2d f = motion.at(x, y);
      out.at(x, y, 0) = static_cast<float>(f.x());
      out.at(x, y, 1) = static_cast<float>(f.y());
    }
  }
  return out;
}

Image subtractAffine(const Image& flow, const AffineMotion& motion) {
  require(!flow.empty() && flow.channels() == 2, ErrorCode::InvalidImage, "subtractAffine",
          "flow must be a non-empty 2-channel image");
  Image out(flow.width(), flow.height(), 2);
  for (int y = 0; y < flow.height(); ++y) {
    for (int x = 0; x < flow.width(); ++x) {
      const Eigen::Vector2d f = motion.at(x, y);
      out.at(x, y, 0) = static_cast<float>(flow.at(x, y, 0) - f.x());
      out.at(x, y, 1) = static_cast<float>(flow.at(x, y, 1) - f.y());
    }
  }
  return out;
}

}  // namespace strand::motion
