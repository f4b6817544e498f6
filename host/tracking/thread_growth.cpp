#include "strand/tracking/thread_growth.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <queue>
#include <string>

#include "strand/error.hpp"

namespace strand::tracking {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
}

void GrowthOptions::validate() const {
  require(std::isfinite(rho) && rho >= 0, ErrorCode::InvalidArgument, "thread growth",
          "rho must be finite and >= 0, got " + std::to_string(rho));
  require(std::isfinite(maxCost) && maxCost > 0, ErrorCode::InvalidArgument, "thread growth",
          "L_max (maxCost) must be finite and > 0, got " + std::to_string(maxCost));
  require(minVesselness > 0 && minVesselness < 1, ErrorCode::InvalidArgument, "thread growth",
          "minVesselness must be in (0, 1), got " + std::to_string(minVesselness));
}

double growthStepCost(double v, bool diagonal, double rho) {
  if (!(v > 0)) return kInf;
  return (diagonal ? std::numbers::sqrt2 : 1.0) / std::pow(v, rho);
}

bool PixelGrowth::reached(int x, int y) const {
  return x >= 0 && y >= 0 && x < width && y < height && std::isfinite(cost[index(x, y)]);
}

std::vector<Eigen::Vector2i> PixelGrowth::pathTo(int x, int y) const {
  std::vector<Eigen::Vector2i> path;
  if (!reached(x, y)) return path;
  for (int i = index(x, y); i >= 0; i = parent[i]) path.push_back(pixel(i));
  std::reverse(path.begin(), path.end());
  return path;
}

Image normalisedVesselness(const Image& vesselness) {
  validateImage(vesselness, 1, "thread growth vesselness");
  float peak = 0;
  for (int y = 0; y < vesselness.height(); ++y)
    for (int x = 0; x < vesselness.width(); ++x) peak = std::max(peak, vesselness.at(x, y));
  require(peak > 0, ErrorCode::InvalidImage, "thread growth vesselness",
          "no positive value: nothing to grow on");
  Image out(vesselness.width(), vesselness.height(), 1);
  for (int y = 0; y < vesselness.height(); ++y)
    for (int x = 0; x < vesselness.width(); ++x) out.at(x, y) = std::max(0.0f, vesselness.at(x, y) / peak);
  return out;
}

PixelGrowth growPixels(const Image& vesselness, const Eigen::Vector2i& seed, const GrowthOptions& options) {
  options.validate();
  const Image v = normalisedVesselness(vesselness);
  PixelGrowth g;
  g.width = v.width();
  g.height = v.height();
  require(seed.x() >= 0 && seed.y() >= 0 && seed.x() < g.width && seed.y() < g.height,
          ErrorCode::InvalidArgument, "thread growth",
          "seed (" + std::to_string(seed.x()) + ", " + std::to_string(seed.y()) + ") is outside the " +
              std::to_string(g.width) + "x" + std::to_string(g.height) + " image");
  require(v.at(seed.x(), seed.y()) >= options.minVesselness, ErrorCode::InvalidArgument, "thread growth",
          "seed (" + std::to_string(seed.x()) + ", " + std::to_string(seed.y()) + ") is on no ridge (V/max " +
              std::to_string(v.at(seed.x(), seed.y())) + " < " + std::to_string(options.minVesselness) + ")");
  const std::size_t n = static_cast<std::size_t>(g.width) * g.height;
  g.cost.assign(n, kInf);
  g.parent.assign(n, -1);
  std::vector<char> settled(n, 0);
  using Entry = std::pair<double, int>;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<>> active;
  const int s = g.index(seed.x(), seed.y());
  g.cost[s] = 0;
  active.push({0.0, s});
  while (!active.empty()) {
    const auto [c, i] = active.top();
    active.pop();
    if (settled[i] || c > g.cost[i]) continue;  // a stale queue entry
    settled[i] = 1;
    g.order.push_back(i);
    const Eigen::Vector2i p = g.pixel(i);
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dx = -1; dx <= 1; ++dx) {
        const int x = p.x() + dx, y = p.y() + dy;
        if ((dx == 0 && dy == 0) || x < 0 || y < 0 || x >= g.width || y >= g.height) continue;
        const double vk = v.at(x, y);
        if (vk < options.minVesselness) continue;
        const double next = c + growthStepCost(vk, dx != 0 && dy != 0, options.rho);
        const int k = g.index(x, y);
        // Algorithm 2, lines 8-12: keep the cheaper cost; grow on below L_max.
        if (next < g.cost[k] && next < options.maxCost && !settled[k]) {
          g.cost[k] = next;
          g.parent[k] = i;
          active.push({next, k});
        }
      }
    }
  }
  return g;
}

}  // namespace strand::tracking
