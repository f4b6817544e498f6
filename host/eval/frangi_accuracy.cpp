#include "strand/eval/frangi_accuracy.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "strand/eval/orientation.hpp"
#include "strand/eval/synthetic_lines.hpp"
#include "strand/segmentation.hpp"

namespace strand::eval {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr int kW = 128, kH = 96;

ErrorStats summarize(std::vector<double> e) {
  ErrorStats s;
  s.pixels = static_cast<int>(e.size());
  if (e.empty()) return s;
  std::sort(e.begin(), e.end());
  s.maxDeg = e.back();
  s.medianDeg = e[e.size() / 2];
  s.p95Deg = e[static_cast<std::size_t>(0.95 * static_cast<double>(e.size() - 1))];
  return s;
}

// Errors on pixels within 0.5 px of line l, at least `margin` from the
// border and `exclR` from (ex, ey).
void centreErrors(const SegmentationResult& r, const LineSpec& l, int margin, std::vector<double>& out,
                  double ex = -1e9, double ey = -1e9, double exclR = 0) {
  const double tx = std::cos(l.angleRad), ty = std::sin(l.angleRad);
  for (int y = margin; y < kH - margin; ++y) {
    for (int x = margin; x < kW - margin; ++x) {
      const double d = -(x - l.cx) * ty + (y - l.cy) * tx;
      if (std::fabs(d) > 0.5 || std::hypot(x - ex, y - ey) < exclR) continue;
      out.push_back(orientationErrorDeg(r.direction.at(x, y, 0), r.direction.at(x, y, 1), tx, ty));
    }
  }
}

FrangiParams single(double sigma, Polarity pol = Polarity::Bright) {
  FrangiParams p;
  p.sigmas = {static_cast<float>(sigma)};
  p.polarity = pol;
  return p;
}

std::string fmt(const char* format, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, format, v);
  return buf;
}

}  // namespace

ErrorStats straightLineDirection(Backend& backend, double width) {
  std::vector<double> errs;
  const FrangiParams bright = single(std::sqrt(2.0) * width),
                     dark = single(std::sqrt(2.0) * width, Polarity::Dark);
  const int margin = FrangiParams::radiusFor(bright.sigmas[0]) + 1;
  for (int a = 0; a < 24; ++a) {
    for (double amp : {0.4, -0.4}) {
      const LineSpec l{64.3, 48.2, a * 7.5 * kPi / 180.0, width, amp};
      const auto r = segment(backend, renderLines(kW, kH, {l}, 0.5), amp > 0 ? bright : dark);
      centreErrors(r, l, margin, errs);
    }
  }
  return summarize(errs);
}

double peakOffset(Backend& backend, double width) {
  double worst = 0;
  const FrangiParams p = single(std::sqrt(2.0) * width);
  const int margin = FrangiParams::radiusFor(p.sigmas[0]) + 4;
  for (int a = 0; a < 12; ++a) {
    const double ang = (a * 15.0 + 3.0) * kPi / 180.0;
    const LineSpec l{63.37, 47.71, ang, width, 0.4};
    const auto r = segment(backend, renderLines(kW, kH, {l}, 0.3), p);
    // Cross-sections along rows (steep lines) or columns (flat ones).
    const bool steep = std::fabs(std::sin(ang)) > std::fabs(std::cos(ang));
    const double tx = std::cos(ang), ty = std::sin(ang);
    const int n = steep ? kH : kW;
    for (int t = margin; t < n - margin; ++t) {
      const double cross = steep ? l.cx + (t - l.cy) * tx / ty : l.cy + (t - l.cx) * ty / tx;
      const int ci = static_cast<int>(std::lround(cross));
      if (ci < margin || ci >= (steep ? kW : kH) - margin) continue;
      auto V = [&](int u) { return steep ? r.vesselness.at(u, t) : r.vesselness.at(t, u); };
      int best = ci;
      for (int u = ci - 2; u <= ci + 2; ++u) {
        if (V(u) > V(best)) best = u;
      }
      const double ym = V(best - 1), y0 = V(best), yp = V(best + 1);
      const double off = 0.5 * (ym - yp) / (ym - 2 * y0 + yp);
      // Along-row error times |sin| (or |cos|) is the normal distance.
      worst = std::max(worst, std::fabs(best + off - cross) * (steep ? std::fabs(ty) : std::fabs(tx)));
    }
  }
  return worst;
}

double winningSigma(Backend& backend, double width) {
  FrangiParams p;
  p.sigmas.clear();
  for (float s = 1.0f; s <= 6.01f; s += 0.25f) p.sigmas.push_back(s);
  const auto r = segment(backend, renderLines(kW, kH, {{64.0, 48.0, 0.5, width, 0.4}}, 0.3), p);
  return p.sigmas[static_cast<std::size_t>(r.scale.at(64, 48))];
}

ErrorStats circleDirection(Backend& backend, double radius) {
  const double cx = 64.2, cy = 47.9;
  const auto r = segment(backend, renderCircle(kW, kH, cx, cy, radius, 1.8, 0.4, 0.3), single(2.5));
  std::vector<double> errs;
  for (int y = 0; y < kH; ++y) {
    for (int x = 0; x < kW; ++x) {
      const double d = std::hypot(x - cx, y - cy);
      if (std::fabs(d - radius) > 0.5) continue;
      errs.push_back(
          orientationErrorDeg(r.direction.at(x, y, 0), r.direction.at(x, y, 1), -(y - cy) / d, (x - cx) / d));
    }
  }
  return summarize(errs);
}

ErrorStats crossingDirection(Backend& backend, double angleDeg) {
  const LineSpec a{64.0, 48.0, 30.0 * kPi / 180.0, 1.5, 0.4};
  const LineSpec b{64.0, 48.0, (30.0 + angleDeg) * kPi / 180.0, 1.5, 0.4};
  const double sigma = 2.1;
  const auto r = segment(backend, renderLines(kW, kH, {a, b}, 0.3), single(sigma));
  ErrorStats worst;
  for (const auto& l : {a, b}) {
    std::vector<double> errs;
    centreErrors(r, l, FrangiParams::radiusFor(static_cast<float>(sigma)) + 1, errs, 64.0, 48.0,
                 6 * sigma + 3 * 1.5);
    const ErrorStats s = summarize(errs);
    if (worst.pixels == 0 || s.maxDeg > worst.maxDeg) worst = s;
  }
  return worst;
}

ErrorStats noisyLineDirection(Backend& backend, double noise) {
  const LineSpec l{64.3, 48.2, 0.7, 2.0, 0.4};
  Image img = renderLines(kW, kH, {l}, 0.3);
  addNoise(img, noise, 7);
  const FrangiParams p = single(2.83);
  std::vector<double> errs;
  centreErrors(segment(backend, img, p), l, FrangiParams::radiusFor(2.83f) + 1, errs);
  return summarize(errs);
}

std::vector<AccuracyRow> frangiAccuracyReport(Backend& backend) {
  std::vector<AccuracyRow> rows;
  for (double w : {1.0, 2.0, 3.0}) {
    const ErrorStats s = straightLineDirection(backend, w);
    rows.push_back({"straight lines, direction", "w=" + fmt("%.1f", w) + ", 24 angles, bright+dark",
                    "max error (deg)", s.maxDeg, 0.5});
  }
  for (double w : {1.5, 2.5}) {
    rows.push_back({"peak position", "w=" + fmt("%.1f", w) + ", 12 angles", "worst offset (px)",
                    peakOffset(backend, w), 0.1});
  }
  for (double w : {1.0, 1.5, 2.0, 3.0}) {
    rows.push_back({"winning scale",
                    "w=" + fmt("%.1f", w) + ", expected sqrt(2) w = " + fmt("%.2f", std::sqrt(2.0) * w),
                    "winning sigma", winningSigma(backend, w), 0.26});
  }
  rows.push_back({"circle r=30, direction", "w=1.8, sigma 2.5", "max error (deg)",
                  circleDirection(backend, 30.0).maxDeg, 0.5});
  for (double a : {70.0, 90.0}) {
    rows.push_back({"crossing, direction away from crossing", fmt("%.0f", a) + " deg, w=1.5",
                    "max error (deg)", crossingDirection(backend, a).maxDeg, 0.5});
  }
  for (double n : {0.03, 0.1}) {
    const ErrorStats s = noisyLineDirection(backend, n);
    rows.push_back({"noisy line, direction", "noise " + fmt("%.2f", n) + " on contrast 0.4",
                    "median error (deg)", s.medianDeg, n < 0.05 ? 1.0 : 0.0});
    rows.push_back({"noisy line, direction", "noise " + fmt("%.2f", n) + " on contrast 0.4",
                    "p95 error (deg)", s.p95Deg, n < 0.05 ? 2.5 : 0.0});
  }
  return rows;
}

std::string accuracyTable(const std::vector<AccuracyRow>& rows) {
  std::string out = "| test | setting | metric | measured | test bound |\n|---|---|---|---|---|\n";
  for (const auto& r : rows) {
    char line[320];
    if (r.bound > 0) {
      std::snprintf(line, sizeof line, "| %s | %s | %s | %.4f | %s%.2f |\n", r.test.c_str(),
                    r.setting.c_str(), r.metric.c_str(), r.value,
                    r.metric == "winning sigma" ? "+/- " : "<= ", r.bound);
    } else {
      std::snprintf(line, sizeof line, "| %s | %s | %s | %.4f | (reported) |\n", r.test.c_str(),
                    r.setting.c_str(), r.metric.c_str(), r.value);
    }
    out += line;
  }
  return out;
}

io::Json accuracyJson(const std::vector<AccuracyRow>& rows) {
  io::Json a = io::Json::array();
  for (const auto& r : rows) {
    a.push_back({{"test", r.test},
                 {"setting", r.setting},
                 {"metric", r.metric},
                 {"value", r.value},
                 {"bound", r.bound}});
  }
  return a;
}

}  // namespace strand::eval
