#include "strand/eval/blur_mode_eval.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

#include "strand/device.hpp"
#include "strand/eval/orientation.hpp"
#include "strand/eval/synthetic_lines.hpp"
#include "strand/segmentation.hpp"

namespace strand::eval {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr int kW = 192, kH = 144;
constexpr double kLineWidth = 1.5;

// Ground truth: the unit tangent of the nearest thread at a centre-line
// pixel, or nothing when the pixel is not on a centre line.
struct Truth {
  bool onLine = false;
  double tx = 1, ty = 0;
  double crossingDist = 1e9;  // distance to the crossing point, if any
};

struct Scene {
  std::string name;
  Image image;
  std::vector<Truth> truth;  // kW * kH
};

Scene lines(const std::string& name, const std::vector<LineSpec>& ls, bool crossing) {
  Scene s{name, renderLines(kW, kH, ls, 0.3), std::vector<Truth>(kW * kH)};
  for (int y = 0; y < kH; ++y) {
    for (int x = 0; x < kW; ++x) {
      Truth& t = s.truth[static_cast<std::size_t>(y) * kW + x];
      double best = 0.5;
      for (const auto& l : ls) {
        const double tx = std::cos(l.angleRad), ty = std::sin(l.angleRad);
        const double d = std::fabs(-(x - l.cx) * ty + (y - l.cy) * tx);
        if (d <= best) {
          best = d;
          t.onLine = true;
          t.tx = tx;
          t.ty = ty;
        }
      }
      if (crossing) t.crossingDist = std::hypot(x - ls[0].cx, y - ls[0].cy);
    }
  }
  return s;
}

Scene circle(const std::string& name, double radius) {
  const double cx = kW / 2.0 + 0.3, cy = kH / 2.0 - 0.2;
  Scene s{name, renderCircle(kW, kH, cx, cy, radius, kLineWidth, 0.4, 0.3), std::vector<Truth>(kW * kH)};
  for (int y = 0; y < kH; ++y) {
    for (int x = 0; x < kW; ++x) {
      const double d = std::hypot(x - cx, y - cy);
      Truth& t = s.truth[static_cast<std::size_t>(y) * kW + x];
      if (std::fabs(d - radius) <= 0.5) {
        t.onLine = true;
        t.tx = -(y - cy) / d;
        t.ty = (x - cx) / d;
      }
    }
  }
  return s;
}

}  // namespace

std::vector<BlurEvalRow> evaluateBlurModes() {
  const double a = 0.4;
  std::vector<Scene> scenes;
  scenes.push_back(lines("straight", {{96.3, 72.2, 0.6, kLineWidth, a}}, false));
  scenes.push_back(circle("curve r=40", 40.0));
  scenes.push_back(circle("curve r=10", 10.0));
  scenes.push_back(lines("crossing 90deg",
                         {{96.0, 72.0, 0.3, kLineWidth, a}, {96.0, 72.0, 0.3 + kPi / 2, kLineWidth, a}},
                         true));
  scenes.push_back(lines("crossing 30deg",
                         {{96.0, 72.0, 0.3, kLineWidth, a}, {96.0, 72.0, 0.3 + kPi / 6, kLineWidth, a}},
                         true));

  DeviceRequest req;
  req.backend = "cpu";
  auto be = createBackend(req);
  FrangiParams fp;
  fp.sigmas = {static_cast<float>(std::sqrt(2.0) * kLineWidth)};
  fp.cAuto = true;
  const int margin = FrangiParams::radiusFor(fp.sigmas[0]) + 4;

  struct Method {
    std::string name;
    std::optional<BlurParams> blur;
  };
  const std::vector<Method> methods{{"none", std::nullopt},
                                    {"sign s=1", BlurParams{1.0f, BlurMode::Sign}},
                                    {"tensor s=1", BlurParams{1.0f, BlurMode::Tensor}},
                                    {"sign s=2", BlurParams{2.0f, BlurMode::Sign}},
                                    {"tensor s=2", BlurParams{2.0f, BlurMode::Tensor}}};
  std::vector<BlurEvalRow> rows;
  for (const auto& sc : scenes) {
    for (double noise : {0.0, 0.05, 0.1, 0.2}) {
      Image img = sc.image;
      if (noise > 0) addNoise(img, noise, 17);
      for (const auto& m : methods) {
        const auto r = segment(*be, img, fp, m.blur);
        const Image& dir = m.blur ? r.blurred : r.direction;
        std::map<std::string, std::vector<double>> errs;
        for (int y = margin; y < kH - margin; ++y) {
          for (int x = margin; x < kW - margin; ++x) {
            const Truth& t = sc.truth[static_cast<std::size_t>(y) * kW + x];
            if (!t.onLine || t.crossingDist < 2.0) continue;
            const std::string region = t.crossingDist > 1e8  ? "centre line"
                                       : t.crossingDist < 10 ? "near crossing"
                                                             : "away from crossing";
            errs[region].push_back(orientationErrorDeg(dir.at(x, y, 0), dir.at(x, y, 1), t.tx, t.ty));
          }
        }
        for (auto& [region, e] : errs) {
          std::sort(e.begin(), e.end());
          double mean = 0;
          for (double v : e) mean += v;
          mean /= static_cast<double>(e.size());
          rows.push_back(
              {sc.name, noise, region, m.name, mean,
               e[std::min(e.size() - 1, static_cast<std::size_t>(0.9 * static_cast<double>(e.size())))],
               static_cast<int>(e.size())});
        }
      }
    }
  }
  return rows;
}

std::string blurEvalTable(const std::vector<BlurEvalRow>& rows) {
  // One line per (scene, noise, region), one column per method: mean error.
  std::vector<std::string> methods;
  std::vector<const BlurEvalRow*> keys;
  auto sameKey = [](const BlurEvalRow& a, const BlurEvalRow& b) {
    return a.scene == b.scene && a.noise == b.noise && a.region == b.region;
  };
  for (const auto& r : rows) {
    if (std::find(methods.begin(), methods.end(), r.method) == methods.end()) methods.push_back(r.method);
    if (std::none_of(keys.begin(), keys.end(), [&](const BlurEvalRow* k) { return sameKey(*k, r); })) {
      keys.push_back(&r);
    }
  }
  std::string out = "| scene | noise | region | pixels |";
  for (const auto& m : methods) out += " " + m + " |";
  out += "\n|---|---|---|---|";
  for (std::size_t i = 0; i < methods.size(); ++i) out += "---|";
  out += "\n";
  for (const BlurEvalRow* k : keys) {
    char head[160];
    std::snprintf(head, sizeof head, "| %s | %.2f | %s | %d |", k->scene.c_str(), k->noise, k->region.c_str(),
                  k->pixels);
    out += head;
    for (const auto& m : methods) {
      for (const auto& r : rows) {
        if (sameKey(r, *k) && r.method == m) {
          char cell[48];
          std::snprintf(cell, sizeof cell, " %.2f |", r.meanErrDeg);
          out += cell;
        }
      }
    }
    out += "\n";
  }
  return out;
}

io::Json blurEvalJson(const std::vector<BlurEvalRow>& rows) {
  io::Json a = io::Json::array();
  for (const auto& r : rows) {
    a.push_back({{"scene", r.scene},
                 {"noise", r.noise},
                 {"region", r.region},
                 {"method", r.method},
                 {"mean_error_deg", r.meanErrDeg},
                 {"p90_error_deg", r.p90ErrDeg},
                 {"pixels", r.pixels}});
  }
  return a;
}

}  // namespace strand::eval
