#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "strand/error.hpp"
#include "strand/optical_flow.hpp"

namespace strand {
namespace {

const char* kCtx = "optical flow";

std::string num(float v) {
  // std::to_string prints 6 decimals, which hides 1e-7 and shows 0.750000.
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", static_cast<double>(v));
  return buf;
}

void requireFinite(float v, const char* name) {
  require(std::isfinite(v), ErrorCode::InvalidArgument, kCtx,
          std::string(name) + " must be finite, got " + num(v));
}

int levelSize(int size, double scale) {
  return std::max(1, static_cast<int>(std::lround(size * scale)));
}

}  // namespace

void FlowParams::validate(int width, int height) const {
  requireFinite(alpha, "alpha");
  requireFinite(gamma, "gamma");
  requireFinite(epsilon, "epsilon");
  requireFinite(eta, "eta (scale factor)");
  requireFinite(presmooth, "presmooth sigma");
  requireFinite(omega, "omega");
  require(alpha > 0.0f, ErrorCode::InvalidArgument, kCtx, "alpha must be positive, got " + num(alpha));
  require(gamma >= 0.0f, ErrorCode::InvalidArgument, kCtx, "gamma must be >= 0, got " + num(gamma));
  require(epsilon > 0.0f, ErrorCode::InvalidArgument, kCtx, "epsilon must be positive, got " + num(epsilon));
  require(eta > 0.0f && eta < 1.0f, ErrorCode::InvalidArgument, kCtx,
          "eta (scale factor) must be in (0, 1), got " + num(eta));
  // Below 0.3 a level skips most of the detail of the one above it.
  require(eta >= 0.3f, ErrorCode::InvalidArgument, kCtx,
          "eta (scale factor) must be at least 0.3, got " + num(eta));
  require(presmooth >= 0.0f && presmooth <= 16.0f, ErrorCode::InvalidArgument, kCtx,
          "presmooth sigma must be in [0, 16] pixels, got " + num(presmooth));
  require(
      minLevelSize >= 4, ErrorCode::InvalidArgument, kCtx,
      "min level size must be at least 4 pixels (the 5-point stencil), got " + std::to_string(minLevelSize));
  require(levels >= 0 && levels <= 100, ErrorCode::InvalidArgument, kCtx,
          "levels must be 0 (auto) .. 100, got " + std::to_string(levels));
  require(outerIterations >= 1 && outerIterations <= 1000, ErrorCode::InvalidArgument, kCtx,
          "outer iterations must be 1..1000, got " + std::to_string(outerIterations));
  require(innerIterations >= 1 && innerIterations <= 1000, ErrorCode::InvalidArgument, kCtx,
          "inner iterations must be 1..1000, got " + std::to_string(innerIterations));
  require(sorIterations >= 1 && sorIterations <= 10000, ErrorCode::InvalidArgument, kCtx,
          "SOR iterations must be 1..10000, got " + std::to_string(sorIterations));
  require(omega > 0.0f && omega < 2.0f, ErrorCode::InvalidArgument, kCtx,
          "omega must be in (0, 2), got " + num(omega));
  require(border == FlowBorder::Clamp || border == FlowBorder::Mirror, ErrorCode::InvalidArgument, kCtx,
          "unknown border mode");
  if (width > 0 || height > 0) (void)flowPyramid(*this, width, height);
}

std::vector<FlowLevel> flowPyramid(const FlowParams& params, int width, int height) {
  const std::string size = std::to_string(width) + "x" + std::to_string(height);
  require(width > 0 && height > 0, ErrorCode::InvalidArgument, kCtx,
          "frame size must be positive, got " + size);
  require(std::min(width, height) >= params.minLevelSize, ErrorCode::InvalidArgument, kCtx,
          "cannot build a pyramid: the " + size + " frame is smaller than the min level size " +
              std::to_string(params.minLevelSize));
  std::vector<FlowLevel> out{{width, height}};
  const std::size_t wanted = params.levels > 0 ? static_cast<std::size_t>(params.levels) : 1000;
  for (int k = 1; out.size() < wanted; ++k) {
    const double s = std::pow(static_cast<double>(params.eta), k);
    const FlowLevel l{levelSize(width, s), levelSize(height, s)};
    if (std::min(l.width, l.height) < params.minLevelSize) {
      require(params.levels == 0, ErrorCode::InvalidArgument, kCtx,
              "cannot build a pyramid of " + std::to_string(params.levels) + " levels for a " + size +
                  " frame with eta " + num(params.eta) + " and min level size " +
                  std::to_string(params.minLevelSize) + ": at most " + std::to_string(out.size()) + " fit");
      break;
    }
    // With eta close to 1, rounding can repeat a size; keep distinct levels.
    if (l.width == out.back().width && l.height == out.back().height) continue;
    out.push_back(l);
  }
  return out;
}

std::vector<float> flowGaussianTaps(float sigma) {
  if (!(sigma > 0.0f)) return {1.0f};
  const int r = std::max(1, static_cast<int>(std::ceil(3.0f * sigma)));
  std::vector<double> g(2 * static_cast<std::size_t>(r) + 1);
  double sum = 0;
  for (int i = -r; i <= r; ++i) {
    g[static_cast<std::size_t>(i + r)] = std::exp(-0.5 * i * i / (static_cast<double>(sigma) * sigma));
    sum += g[static_cast<std::size_t>(i + r)];
  }
  std::vector<float> out(g.size());
  for (std::size_t i = 0; i < g.size(); ++i) out[i] = static_cast<float>(g[i] / sum);
  return out;
}

float flowAntiAliasSigma(float eta) {
  // The usual choice for Gaussian pyramids of factor eta (as in the IPOL
  // Brox implementation of Sanchez et al. 2013): 0.6 sqrt(1/eta^2 - 1).
  return 0.6f * std::sqrt(1.0f / (eta * eta) - 1.0f);
}

}  // namespace strand
