#include <algorithm>
#include <cmath>
#include <string>

#include "strand/error.hpp"
#include "strand/frangi.hpp"

namespace strand {

int FrangiParams::radiusFor(float sigma) {
  return std::max(1, static_cast<int>(std::ceil(4.0f * sigma - 1e-4f)));
}

void FrangiParams::validate(int width, int height) const {
  const std::string ctx = "frangi";
  require(!sigmas.empty(), ErrorCode::InvalidArgument, ctx, "at least one sigma is required");
  require(sigmas.size() <= 32, ErrorCode::InvalidArgument, ctx, "at most 32 sigmas are supported");
  for (float s : sigmas) {
    require(std::isfinite(s) && s > 0.0f, ErrorCode::InvalidArgument, ctx,
            "sigma must be a positive finite number, got " + std::to_string(s));
    require(s <= 64.0f, ErrorCode::InvalidArgument, ctx,
            "sigma must be at most 64 pixels, got " + std::to_string(s));
    if (width > 0 && height > 0) {
      const int r = radiusFor(s);
      require(2 * r + 1 <= std::min(width, height), ErrorCode::InvalidArgument, ctx,
              "sigma " + std::to_string(s) + " needs a " + std::to_string(2 * r + 1) +
                  "-pixel kernel, larger than the " + std::to_string(width) + "x" + std::to_string(height) +
                  " image");
    }
  }
  require(std::isfinite(beta) && beta > 0.0f, ErrorCode::InvalidArgument, ctx,
          "beta must be positive, got " + std::to_string(beta));
  require(cAuto || (std::isfinite(c) && c > 0.0f), ErrorCode::InvalidArgument, ctx,
          "c must be positive (or auto), got " + std::to_string(c));
}

GaussianDerivativeKernels makeGaussianDerivativeKernels(float sigma) {
  GaussianDerivativeKernels k;
  const int r = FrangiParams::radiusFor(sigma);
  const int n = 2 * r + 1;
  k.radius = r;
  k.taps.assign(3 * static_cast<std::size_t>(n), 0.0f);
  std::vector<double> g0(n), g1(n), g2(n);
  const double s2 = static_cast<double>(sigma) * sigma;
  for (int i = 0; i < n; ++i) {
    const double x = i - r;
    const double g = std::exp(-x * x / (2.0 * s2));
    g0[i] = g;
    g1[i] = -x / s2 * g;
    g2[i] = (x * x / (s2 * s2) - 1.0 / s2) * g;
  }
  // Exact moments on the integer grid (see the header).
  double sum0 = 0, m1 = 0;
  for (int i = 0; i < n; ++i) sum0 += g0[i];
  for (int i = 0; i < n; ++i) g0[i] /= sum0;
  for (int i = 0; i < n; ++i) m1 += (i - r) * g1[i];
  for (int i = 0; i < n; ++i) g1[i] *= -1.0 / m1;
  // Remove the DC term with the smoothing shape (keeps the profile), then scale.
  double dc = 0;
  for (int i = 0; i < n; ++i) dc += g2[i];
  for (int i = 0; i < n; ++i) g2[i] -= dc * g0[i];
  double m2 = 0;
  for (int i = 0; i < n; ++i) m2 += static_cast<double>(i - r) * (i - r) * g2[i];
  for (int i = 0; i < n; ++i) g2[i] *= 2.0 / m2;
  for (int i = 0; i < n; ++i) {
    k.taps[i] = static_cast<float>(g0[i]);
    k.taps[n + i] = static_cast<float>(g1[i]);
    k.taps[2 * n + i] = static_cast<float>(g2[i]);
  }
  return k;
}

}  // namespace strand
