#include "strand/tracking/thread_initialisation.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <queue>
#include <string>
#include <tuple>

#include "strand/error.hpp"
#include "strand/geometry/camera_model.hpp"
#include "strand/geometry/epipolar.hpp"
#include "strand/geometry/triangulation.hpp"
#include "strand/tracking/thread_fit.hpp"

namespace strand::tracking {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr const char* kWhat = "thread initialisation";

std::string pixelText(const Eigen::Vector2i& p) {
  return "(" + std::to_string(p.x()) + ", " + std::to_string(p.y()) + ")";
}

// One image's side of the stereo growth.
struct GrowingView {
  Image v;  // normalised vesselness
  const geometry::Intrinsics* camera = nullptr;
  std::vector<double> cost, pathPx;
  std::vector<int> anchor;  // the match a pixel grew from
  // Per match: the ridge's strength there (the strongest V of its 3x3),
  // the scale of Eq. 3.3's cost for the pixels grown from it.
  std::vector<double> anchorStrength;
  std::vector<char> settled;
  std::vector<Eigen::Vector2d> undistorted;

  int width() const { return v.width(); }
  int index(const Eigen::Vector2i& p) const { return p.y() * v.width() + p.x(); }
  Eigen::Vector2i pixel(int i) const { return {i % v.width(), i / v.width()}; }
  void init(const Image& vesselness, const geometry::Intrinsics& cam) {
    v = normalisedVesselness(vesselness);
    camera = &cam;
    const std::size_t n = static_cast<std::size_t>(v.width()) * v.height();
    cost.assign(n, kInf);
    pathPx.assign(n, 0);
    anchor.assign(n, -1);
    settled.assign(n, 0);
    undistorted.resize(n);
    for (int i = 0; i < static_cast<int>(n); ++i)
      undistorted[i] = geometry::undistortPixel(cam, pixel(i).cast<double>());
  }
};

// A ridge that an epipolar line meets: its strongest pixel and how far the
// line runs along it (long where the thread lies along the epipolar line,
// so that the match is ambiguous).
struct EpipolarRidge {
  int strongest = -1;
  double spanPx = 0;
};

// The right-image ridges that a left pixel's epipolar line meets: right
// pixels within maxError of the line, grouped by 8-connectivity.
std::vector<EpipolarRidge> epipolarRidges(const Eigen::Matrix3d& F, const GrowingView& right,
                                          const Eigen::Vector2d& leftUndist, double minV, double maxError) {
  const Eigen::Vector3d line = geometry::epipolarLineRight(F, leftUndist);
  const int w = right.width(), h = right.v.height();
  std::vector<char> near(static_cast<std::size_t>(w) * h, 0);
  for (int i = 0; i < w * h; ++i) {
    const Eigen::Vector2i p = right.pixel(i);
    const Eigen::Vector2d u = right.undistorted[i];
    near[i] = right.v.at(p.x(), p.y()) >= minV &&
              std::fabs(line.x() * u.x() + line.y() * u.y() + line.z()) <= maxError;
  }
  std::vector<EpipolarRidge> best;
  std::vector<char> seen(near.size(), 0);
  for (int i = 0; i < w * h; ++i) {
    if (!near[i] || seen[i]) continue;
    int strongest = i;
    std::vector<int> stack{i};
    seen[i] = 1;
    double lo = kInf, hi = -kInf;  // the extent along the line
    while (!stack.empty()) {
      const int k = stack.back();
      stack.pop_back();
      const Eigen::Vector2i p = right.pixel(k);
      const double along = -line.y() * right.undistorted[k].x() + line.x() * right.undistorted[k].y();
      lo = std::min(lo, along);
      hi = std::max(hi, along);
      if (right.v.at(p.x(), p.y()) > right.v.at(right.pixel(strongest).x(), right.pixel(strongest).y()))
        strongest = k;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const int x = p.x() + dx, y = p.y() + dy;
          if (x < 0 || y < 0 || x >= w || y >= h) continue;
          const int j = y * w + x;
          if (near[j] && !seen[j]) {
            seen[j] = 1;
            stack.push_back(j);
          }
        }
    }
    best.push_back({strongest, hi - lo});
  }
  return best;
}

// The strongest V of the 3x3 window around p: the ridge's local strength
// (a matched pixel may lie off the ridge's centre).
double localStrength(const Image& v, const Eigen::Vector2i& p) {
  float best = v.at(p.x(), p.y());
  for (int dy = -1; dy <= 1; ++dy)
    for (int dx = -1; dx <= 1; ++dx) {
      const int x = p.x() + dx, y = p.y() + dy;
      if (x >= 0 && y >= 0 && x < v.width() && y < v.height()) best = std::max(best, v.at(x, y));
    }
  return best;
}

// The strongest pixel of the 5x5 window around p (a user's click lands
// near, not on, the ridge's centre).
Eigen::Vector2i snapToRidge(const Image& v, const Eigen::Vector2i& p) {
  Eigen::Vector2i best = p;
  for (int dy = -2; dy <= 2; ++dy)
    for (int dx = -2; dx <= 2; ++dx) {
      const int x = p.x() + dx, y = p.y() + dy;
      if (x >= 0 && y >= 0 && x < v.width() && y < v.height() && v.at(x, y) > v.at(best.x(), best.y()))
        best = {x, y};
    }
  return best;
}

// The longest path (in mm) of the tree restricted to `alive` nodes, from
// one end to the other (two farthest-node searches).
std::vector<int> longestPath(const std::vector<StereoThreadPoint>& pts,
                             const std::vector<std::vector<int>>& adj, const std::vector<char>& alive,
                             int start) {
  const auto farthest = [&](int from, std::vector<int>& prev) {
    std::vector<double> dist(pts.size(), -1);
    prev.assign(pts.size(), -1);
    std::vector<int> stack{from};
    dist[from] = 0;
    int far = from;
    while (!stack.empty()) {
      const int k = stack.back();
      stack.pop_back();
      if (dist[k] > dist[far]) far = k;
      for (int j : adj[k]) {
        if (!alive[j] || dist[j] >= 0) continue;
        dist[j] = dist[k] + (pts[j].pointMm - pts[k].pointMm).norm();
        prev[j] = k;
        stack.push_back(j);
      }
    }
    return far;
  };
  std::vector<int> prev;
  const int a = farthest(start, prev);
  const int b = farthest(a, prev);
  std::vector<int> path;
  for (int k = b; k >= 0; k = prev[k]) path.push_back(k);
  return path;
}

double chainLength(const std::vector<StereoThreadPoint>& pts, const std::vector<int>& chain) {
  double s = 0;
  for (std::size_t i = 1; i < chain.size(); ++i)
    s += (pts[chain[i]].pointMm - pts[chain[i - 1]].pointMm).norm();
  return s;
}

// The V-weighted centroid of the 3x3 window: the ridge's centre to a
// fraction of a pixel.
Eigen::Vector2d ridgeCentre(const Image& v, const Eigen::Vector2i& p) {
  Eigen::Vector2d sum = Eigen::Vector2d::Zero();
  double weight = 0;
  for (int dy = -1; dy <= 1; ++dy)
    for (int dx = -1; dx <= 1; ++dx) {
      const int x = p.x() + dx, y = p.y() + dy;
      if (x < 0 || y < 0 || x >= v.width() || y >= v.height()) continue;
      sum += v.at(x, y) * Eigen::Vector2d(x, y);
      weight += v.at(x, y);
    }
  return weight > 0 ? Eigen::Vector2d(sum / weight) : p.cast<double>();
}

// The ridge's direction at p: the main axis of the V-weighted 5x5 window.
Eigen::Vector2d ridgeDirection(const Image& v, const Eigen::Vector2d& centre) {
  Eigen::Matrix2d m = Eigen::Matrix2d::Zero();
  const int cx = static_cast<int>(std::lround(centre.x())), cy = static_cast<int>(std::lround(centre.y()));
  for (int dy = -2; dy <= 2; ++dy)
    for (int dx = -2; dx <= 2; ++dx) {
      const int x = cx + dx, y = cy + dy;
      if (x < 0 || y < 0 || x >= v.width() || y >= v.height()) continue;
      const Eigen::Vector2d d = Eigen::Vector2d(x, y) - centre;
      m += v.at(x, y) * d * d.transpose();
    }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(m);
  return eig.eigenvectors().col(1);
}

// Sub-pixel pair: the left ridge centre, and where its epipolar line
// crosses the right ridge (the pixel grid alone gives depth steps of
// several mm). Where the ridge runs within 20 degrees of the line the
// crossing is ill-conditioned and the right centre is kept.
std::tuple<Eigen::Vector2d, Eigen::Vector2d, bool> refinePair(const geometry::StereoRig& rig,
                                                              const Eigen::Matrix3d& F,
                                                              const GrowingView (&views)[2], int li, int ri) {
  const Eigen::Vector2d left = ridgeCentre(views[0].v, views[0].pixel(li));
  const Eigen::Vector2d right = ridgeCentre(views[1].v, views[1].pixel(ri));
  const Eigen::Vector2d t = ridgeDirection(views[1].v, right);
  const Eigen::Vector3d line = geometry::epipolarLineRight(F, geometry::undistortPixel(rig.left, left));
  const Eigen::Vector2d ru = geometry::undistortPixel(rig.right, right);
  const double across = line.x() * t.x() + line.y() * t.y();
  if (std::fabs(across) < std::sin(20.0 * std::numbers::pi / 180)) return {left, right, false};
  const double s = -(line.x() * ru.x() + line.y() * ru.y() + line.z()) / across;
  return {left, right + std::clamp(s, -2.0, 2.0) * t, true};
}

// The pair's point, or nothing when its rays meet behind a camera (a pair
// that only the epipolar constraint cannot tell from a true one).
std::optional<Eigen::Vector3d> pointInFront(const geometry::StereoRig& rig, const Eigen::Vector2d& left,
                                            const Eigen::Vector2d& right) {
  try {
    return geometry::triangulate(rig, left, right).X;
  } catch (const Error&) {
    return std::nullopt;
  }
}

// The stereo growth of Eq. 3.3-3.4 from a matched seed pair: the parent
// tree of the matched points, [0] the seed pair.
std::vector<StereoThreadPoint> growStereo(const geometry::StereoRig& rig, const Eigen::Matrix3d& F,
                                          GrowingView (&views)[2], int leftSeed, int rightSeed,
                                          const ThreadInitialisationOptions& options) {
  const double minV = options.growth.minVesselness;
  std::vector<StereoThreadPoint> points;
  // The pixels settled per (view, match) at least matchDistancePx from it:
  // the fronts that may match.
  std::vector<std::vector<int>> fronts[2];
  using Entry = std::tuple<double, int, int>;  // cost, view, pixel
  std::priority_queue<Entry, std::vector<Entry>, std::greater<>> active;

  const auto expand = [&](int view, int i) {
    GrowingView& g = views[view];
    const Eigen::Vector2i p = g.pixel(i);
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        const int x = p.x() + dx, y = p.y() + dy;
        if ((dx == 0 && dy == 0) || x < 0 || y < 0 || x >= g.width() || y >= g.v.height()) continue;
        const double vk = g.v.at(x, y);
        const int k = g.index({x, y});
        if (vk < minV) continue;
        // A new match takes over its parent's pixels (a front that ran
        // ahead of the other image's keeps them otherwise); others stay.
        const bool takeOver = g.settled[k] && g.anchor[k] >= 0 && g.anchor[k] == points[g.anchor[i]].parent;
        if (g.settled[k] && !takeOver) continue;
        const bool diagonal = dx != 0 && dy != 0;
        // V relative to the ridge's strength at the last match: a stretch
        // where the whole thread is weaker (farther, thinner) is not cut
        // off by L_max, which stays a limit on gaps along the ridge.
        const double relative = std::min(1.0, vk / g.anchorStrength[g.anchor[i]]);
        const double next = g.cost[i] + growthStepCost(relative, diagonal, options.growth.rho);
        if (next < g.cost[k] && next < options.growth.maxCost) {
          g.cost[k] = next;
          g.settled[k] = 0;
          g.anchor[k] = g.anchor[i];
          g.pathPx[k] = g.pathPx[i] + (diagonal ? std::numbers::sqrt2 : 1.0);
          active.push({next, view, k});
        }
      }
  };
  const auto addMatch = [&](int li, int ri, int parent, const Eigen::Vector3d& X) {
    StereoThreadPoint m;
    std::tie(m.left, m.right, m.acrossEpipolar) = refinePair(rig, F, views, li, ri);
    m.parent = parent;
    const std::optional<Eigen::Vector3d> refined = pointInFront(rig, m.left, m.right);
    m.pointMm = refined ? *refined : X;
    const int id = static_cast<int>(points.size());
    points.push_back(m);
    fronts[0].emplace_back();
    fronts[1].emplace_back();
    // Eq. 3.4's reset: the growth restarts at the matched pair.
    for (int view = 0; view < 2; ++view) {
      const int i = view == 0 ? li : ri;
      GrowingView& g = views[view];
      g.cost[i] = 0;
      g.pathPx[i] = 0;
      g.anchor[i] = id;
      g.settled[i] = 1;
      const double strength = localStrength(g.v, g.pixel(i));
      g.anchorStrength.push_back(
          std::max(strength, options.minRelativeStrength * (id == 0 ? strength : g.anchorStrength[0])));
      expand(view, i);
    }
    return id;
  };
  const std::optional<Eigen::Vector3d> seedPoint =
      pointInFront(rig, views[0].pixel(leftSeed).cast<double>(), views[1].pixel(rightSeed).cast<double>());
  if (!seedPoint) return points;
  addMatch(leftSeed, rightSeed, -1, *seedPoint);

  // A new match must be away from its parent and from its parent's other
  // children (each branch leaves the parent once).
  std::vector<std::vector<int>> children(1);
  const auto farFromFamily = [&](int parent, const Eigen::Vector2d& leftPx) {
    if ((points[parent].left - leftPx).norm() < 0.7 * options.matchDistancePx) return false;
    for (int c : children[parent])
      if ((points[c].left - leftPx).norm() < options.matchDistancePx) return false;
    return true;
  };

  while (!active.empty()) {
    const auto [c, view, i] = active.top();
    active.pop();
    GrowingView& g = views[view];
    if (g.settled[i] || c > g.cost[i]) continue;
    g.settled[i] = 1;
    const int a = g.anchor[i];
    if (g.pathPx[i] >= options.matchDistancePx) {
      // Match against the other view's front of the same parent (Eq. 3.4).
      const int other = 1 - view;
      int best = -1;
      double bestScore = kInf;
      Eigen::Vector3d bestPoint;
      for (int j : fronts[other][a]) {
        if (views[other].anchor[j] != a) continue;  // already matched
        const int li = view == 0 ? i : j, ri = view == 0 ? j : i;
        const geometry::CorrectedMatch cm =
            geometry::correctMatch(F, views[0].undistorted[li], views[1].undistorted[ri]);
        if (cm.epipolarError > options.maxEpipolarErrorPx) continue;
        const double score = cm.epipolarError + 0.5 * std::fabs(g.pathPx[i] - views[other].pathPx[j]);
        if (score >= bestScore) continue;
        const std::optional<Eigen::Vector3d> X =
            pointInFront(rig, views[0].pixel(li).cast<double>(), views[1].pixel(ri).cast<double>());
        if (!X) continue;
        bestScore = score;
        best = j;
        bestPoint = *X;
      }
      const int li = view == 0 ? i : best, ri = view == 0 ? best : i;
      if (best >= 0 && farFromFamily(a, views[0].pixel(li).cast<double>())) {
        const int id = addMatch(li, ri, a, bestPoint);
        children[a].push_back(id);
        children.emplace_back();
        continue;
      }
      fronts[view][a].push_back(i);
    }
    // A front waits, unmatched, for the other image's (Eq. 3.4 needs both).
    if (g.pathPx[i] <= 2 * options.matchDistancePx) expand(view, i);
  }
  return points;
}

}  // namespace

void ThreadInitialisationOptions::validate() const {
  growth.validate();
  require(std::isfinite(matchDistancePx) && matchDistancePx >= 1, ErrorCode::InvalidArgument, kWhat,
          "matchDistancePx must be >= 1, got " + std::to_string(matchDistancePx));
  require(std::isfinite(maxEpipolarErrorPx) && maxEpipolarErrorPx > 0, ErrorCode::InvalidArgument, kWhat,
          "maxEpipolarErrorPx must be > 0, got " + std::to_string(maxEpipolarErrorPx));
  require(std::isfinite(minRelativeStrength) && minRelativeStrength > 0 && minRelativeStrength <= 1,
          ErrorCode::InvalidArgument, kWhat,
          "minRelativeStrength must be in (0, 1], got " + std::to_string(minRelativeStrength));
  require(std::isfinite(mmPerControlPoint) && mmPerControlPoint > 0, ErrorCode::InvalidArgument, kWhat,
          "mmPerControlPoint must be > 0, got " + std::to_string(mmPerControlPoint));
  require(std::isfinite(minCurveMm) && minCurveMm >= 0, ErrorCode::InvalidArgument, kWhat,
          "minCurveMm must be >= 0, got " + std::to_string(minCurveMm));
  require(maxCurves >= 1, ErrorCode::InvalidArgument, kWhat, "maxCurves must be >= 1");
}

Eigen::Vector2i automaticThreadSeed(const geometry::StereoRig& rig, const Image& leftV, const Image& rightV,
                                    const ThreadInitialisationOptions& options) {
  options.validate();
  const Eigen::Matrix3d F = geometry::checkedFundamental(rig.F);
  GrowingView left, right;
  left.init(leftV, rig.left);
  right.init(rightV, rig.right);
  // Candidates: 3x3 maxima of the left V, strongest first.
  std::vector<std::pair<float, int>> maxima;
  for (int y = 1; y + 1 < left.v.height(); ++y)
    for (int x = 1; x + 1 < left.width(); ++x) {
      const float c = left.v.at(x, y);
      if (c < options.growth.minVesselness) continue;
      bool isMax = true;
      for (int dy = -1; dy <= 1 && isMax; ++dy)
        for (int dx = -1; dx <= 1; ++dx)
          if (left.v.at(x + dx, y + dy) > c) isMax = false;
      if (isMax) maxima.push_back({c, left.index({x, y})});
    }
  std::sort(maxima.begin(), maxima.end(), std::greater<>());
  for (const auto& [strength, i] : maxima) {
    const std::vector<EpipolarRidge> ridges = epipolarRidges(
        F, right, left.undistorted[i], options.growth.minVesselness, options.maxEpipolarErrorPx);
    const bool across = std::all_of(ridges.begin(), ridges.end(), [&](const EpipolarRidge& r) {
      return r.spanPx <= options.maxSeedSpanPx;
    });
    if (!ridges.empty() && across) return left.pixel(i);
  }
  throw Error(ErrorCode::InvalidArgument, kWhat,
              "no left ridge point has an epipolar match across a right ridge");
}

ThreadInitialisation initialiseThread(const geometry::StereoRig& rig, const Image& leftV, const Image& rightV,
                                      std::optional<Eigen::Vector2i> leftSeed,
                                      const ThreadInitialisationOptions& options) {
  options.validate();
  require(leftV.width() == rightV.width() && leftV.height() == rightV.height(), ErrorCode::InvalidImage,
          kWhat, "the left and right vesselness images differ in size");
  const Eigen::Matrix3d F = geometry::checkedFundamental(rig.F);
  GrowingView views[2];
  views[0].init(leftV, rig.left);
  views[1].init(rightV, rig.right);
  const double minV = options.growth.minVesselness;

  Eigen::Vector2i seed = leftSeed ? *leftSeed : automaticThreadSeed(rig, leftV, rightV, options);
  require(seed.x() >= 0 && seed.y() >= 0 && seed.x() < views[0].width() && seed.y() < views[0].v.height(),
          ErrorCode::InvalidArgument, kWhat,
          "seed " + pixelText(seed) + " is outside the " + std::to_string(views[0].width()) + "x" +
              std::to_string(views[0].v.height()) + " left image");
  seed = snapToRidge(views[0].v, seed);
  require(views[0].v.at(seed.x(), seed.y()) >= minV, ErrorCode::InvalidArgument, kWhat,
          "seed " + pixelText(leftSeed ? *leftSeed : seed) +
              " is on no ridge (no pixel within 2 px has V/max >= " + std::to_string(minV) + ")");
  // The right seed: the strongest of the ridges on the epipolar line.
  const std::vector<EpipolarRidge> ridges = epipolarRidges(
      F, views[1], views[0].undistorted[views[0].index(seed)], minV, options.maxEpipolarErrorPx);
  require(!ridges.empty(), ErrorCode::InvalidArgument, kWhat,
          "seed " + pixelText(seed) + " has no epipolar match in the right image");
  // Which ridge on the line is the seed's match: the one whose stereo
  // growth matches the most points (a wrong pair's fronts soon stop
  // satisfying the epipolar constraint).
  ThreadInitialisation out;
  for (const EpipolarRidge& r : ridges) {
    GrowingView trial[2] = {views[0], views[1]};
    std::vector<StereoThreadPoint> points =
        growStereo(rig, F, trial, views[0].index(seed), r.strongest, options);
    if (points.size() > out.points.size()) out.points = std::move(points);
  }

  // Order: the longest paths of the parent tree, longest first.
  std::vector<std::vector<int>> adj(out.points.size());
  for (std::size_t k = 1; k < out.points.size(); ++k) {
    adj[k].push_back(out.points[k].parent);
    adj[out.points[k].parent].push_back(static_cast<int>(k));
  }
  std::vector<char> alive(out.points.size(), 1);
  for (int n = 0; n < options.maxCurves; ++n) {
    int start = -1;
    for (std::size_t k = 0; k < alive.size() && start < 0; ++k)
      if (alive[k]) start = static_cast<int>(k);
    if (start < 0) break;
    std::vector<int> best;
    double bestLength = -1;
    // Every component's longest path; keep the longest.
    std::vector<char> seen(alive.size(), 0);
    for (std::size_t k = 0; k < alive.size(); ++k) {
      if (!alive[k] || seen[k]) continue;
      const std::vector<int> path = longestPath(out.points, adj, alive, static_cast<int>(k));
      std::vector<int> stack{static_cast<int>(k)};
      seen[k] = 1;
      while (!stack.empty()) {
        const int q = stack.back();
        stack.pop_back();
        for (int j : adj[q])
          if (alive[j] && !seen[j]) {
            seen[j] = 1;
            stack.push_back(j);
          }
      }
      const double len = chainLength(out.points, path);
      if (len > bestLength) {
        bestLength = len;
        best = path;
      }
    }
    if (bestLength < options.minCurveMm || best.size() < 4) break;
    for (int k : best) alive[k] = 0;
    out.chains.push_back(best);
  }
  require(
      !out.chains.empty(), ErrorCode::InvalidArgument, kWhat,
      "nothing of at least " + std::to_string(options.minCurveMm) + " mm grew from seed " + pixelText(seed));
  for (const std::vector<int>& chain : out.chains) {
    // The fit takes the points where the thread crosses the epipolar lines
    // (their depth is sub-pixel), the chain's ends, and all points when
    // those are too few.
    std::vector<int> fitted;
    for (std::size_t k = 0; k < chain.size(); ++k)
      if (k == 0 || k + 1 == chain.size() || out.points[chain[k]].acrossEpipolar) fitted.push_back(chain[k]);
    if (fitted.size() < chain.size() / 2) fitted = chain;
    Eigen::Matrix3Xd p(3, static_cast<Eigen::Index>(fitted.size()));
    for (std::size_t k = 0; k < fitted.size(); ++k)
      p.col(static_cast<Eigen::Index>(k)) = out.points[fitted[k]].pointMm;
    const double length = chainLength(out.points, chain);
    const int controls = std::clamp(static_cast<int>(std::lround(length / options.mmPerControlPoint)), 4,
                                    static_cast<int>(fitted.size()));
    ThreadFit fit = fitThreadCurve(p, controls);
    out.curves.push_back(fit.curve);
    out.fitRmsMm.push_back(fit.rmsMm);
  }
  return out;
}

}  // namespace strand::tracking
