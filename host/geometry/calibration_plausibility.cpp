#include "strand/geometry/calibration_plausibility.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace strand::geometry {
namespace {

std::string format(const char* fmt, double a, double b = 0, double c = 0) {
  char buf[256];
  std::snprintf(buf, sizeof buf, fmt, a, b, c);
  return buf;
}

// Normalised distance from the principal point to the farthest image corner.
double cornerRadius(const Intrinsics& c) {
  const double fx = c.K(0, 0), fy = c.K(1, 1), cx = c.K(0, 2), cy = c.K(1, 2);
  double r = 0;
  for (double u : {0.0, c.width - 1.0})
    for (double v : {0.0, c.height - 1.0}) r = std::max(r, std::hypot((u - cx) / fx, (v - cy) / fy));
  return r;
}

}  // namespace

std::vector<std::string> implausibleIntrinsics(const Intrinsics& c, const std::string& name) {
  std::vector<std::string> out;
  const auto& d = c.distortion;
  const double k[3] = {d[0], d[1], d[4]};
  const char* kName[3] = {"k1", "k2", "k3"};
  const double r = cornerRadius(c), r2 = r * r;
  double term[3], sum = 0, largest = 0;
  for (int i = 0; i < 3; ++i) {
    term[i] = k[i] * std::pow(r2, i + 1);
    sum += term[i];
    largest = std::max(largest, std::abs(term[i]));
    if (std::abs(term[i]) > kMaxRadialTerm)
      out.push_back(name + ": " + kName[i] +
                    format(" = %.4g moves the image corner by %.0f%% of its radius on its own (limit %.0f%%)",
                           k[i], 100 * std::abs(term[i]), 100 * kMaxRadialTerm));
  }
  if (largest > kCancellingTerm && std::abs(sum) < 0.25 * largest)
    out.push_back(
        name +
        format(": k1 %.4g, k2 %.4g, k3 %.4g are large terms of opposite sign that cancel", k[0], k[1], k[2]) +
        " (an over-fit: wrong outside the area the pattern covered; fix k3: CALIB_FIX_K3, --fix-k3)");
  // r_d(r) = r (1 + k1 r^2 + k2 r^4 + k3 r^6) must grow over the image.
  constexpr int kSteps = 200;
  double previous = 0;
  for (int s = 1; s <= kSteps; ++s) {
    const double x = r * s / kSteps, x2 = x * x;
    const double rd = x * (1 + k[0] * x2 + k[1] * x2 * x2 + k[2] * x2 * x2 * x2);
    if (rd <= previous) {
      out.push_back(name +
                    format(": the radial distortion folds the image back at %.0f%% of the corner radius",
                           100.0 * s / kSteps) +
                    " (not a lens; too few views near the corners, or fix k3: CALIB_FIX_K3, --fix-k3)");
      break;
    }
    previous = rd;
  }
  for (int i : {2, 3}) {
    if (std::abs(d[static_cast<std::size_t>(i)]) > kMaxTangential)
      out.push_back(name + (i == 2 ? ": p1" : ": p2") +
                    format(" = %.4g: tangential distortion over %.3g (typical 1e-3; CALIB_ZERO_TANGENT_DIST, "
                           "--zero-tangent)",
                           d[static_cast<std::size_t>(i)], kMaxTangential));
  }
  const double fx = c.K(0, 0), fy = c.K(1, 1), cx = c.K(0, 2), cy = c.K(1, 2);
  const double ox = (cx - (c.width - 1) / 2.0) / c.width, oy = (cy - (c.height - 1) / 2.0) / c.height;
  if (std::abs(ox) > kMaxPrincipalOffset || std::abs(oy) > kMaxPrincipalOffset)
    out.push_back(name +
                  format(": principal point (%.1f, %.1f) is %.0f%%", cx, cy,
                         100 * std::max(std::abs(ox), std::abs(oy))) +
                  format(" of the image size from the centre (limit %.0f%%)", 100 * kMaxPrincipalOffset));
  if (std::abs(fy / fx - 1) > kMaxAspect)
    out.push_back(
        name + format(": fy / fx = %.3f: pixels are not square (limit %.0f%%)", fy / fx, 100 * kMaxAspect));
  return out;
}

std::vector<std::string> implausibleRig(const StereoRig& rig) {
  std::vector<std::string> out = implausibleIntrinsics(rig.left, "left camera");
  for (auto& s : implausibleIntrinsics(rig.right, "right camera")) out.push_back(std::move(s));
  for (int i : {0, 1}) {
    const double a = rig.left.K(i, i), b = rig.right.K(i, i);
    const double rel = std::abs(a - b) / (0.5 * (a + b));
    if (rel > kMaxFocalMismatch)
      out.push_back(std::string(i == 0 ? "fx" : "fy") +
                    format(" differs between the cameras: left %.1f, right %.1f (%.0f%%", a, b, 100 * rel) +
                    format(", limit %.0f%%; twin cameras agree to a few percent)", 100 * kMaxFocalMismatch));
  }
  return out;
}

std::vector<std::string> implausibleMirror(const MirrorCalibration& c, double mirrorPatternDistance) {
  std::vector<std::string> out;
  if (!std::isfinite(c.distance) || c.distance <= 0)
    out.push_back(format("mirror distance d = %.4g mm is not a positive finite distance", c.distance));
  else if (std::isfinite(mirrorPatternDistance) && c.distance > mirrorPatternDistance)
    out.push_back(
        format("mirror distance d = %.4g mm is farther than the mirrored pattern (%.1f mm), but the "
               "mirror lies between the camera and its image",
               c.distance, mirrorPatternDistance));
  for (const auto& [name, rms] :
       {std::pair<const char*, double>{"direct", c.rmsDirect}, {"mirror", c.rmsMirror}})
    if (!std::isfinite(rms) || rms > kMaxMirrorResidualPx)
      out.push_back(std::string(name) +
                    format(" residual %.4g px RMS is over %.0f px: the fit explains nothing", rms,
                           kMaxMirrorResidualPx));
  return out;
}

}  // namespace strand::geometry
