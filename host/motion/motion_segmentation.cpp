// Exact minimisation of Chen's Eq. 4.4 by one s-t minimum cut
// (Boykov-Kolmogorov max-flow from Boost.Graph, header-only, BSL-1.0).
//
// Graph: one node per pixel, source s = "moving" side, sink t = "static"
// side. With D_x(1) = -xi_motion(x), D_x(0) = -xi_static, the t-links are
//   s -> x  capacity D_x(0) - m_x   (cut when x ends static)
//   x -> t  capacity D_x(1) - m_x   (cut when x ends moving)
// with m_x = min(D_x(0), D_x(1)) so both are >= 0, and each 4-neighbour pair
// gets two opposite arcs of capacity lambda |v(x') - v(x)| (0 when either
// pixel is outside the valid mask). Then
//   E(L) = cut(L) + sum_x m_x.
#include <Eigen/Core>
#include <algorithm>
#include <boost/graph/boykov_kolmogorov_max_flow.hpp>
#include <boost/graph/compressed_sparse_row_graph.hpp>
#include <boost/property_map/property_map.hpp>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "strand/error.hpp"
#include "strand/motion/motion_segmentation.hpp"

namespace strand::motion {
namespace {

constexpr const char* kWhere = "segmentMotion";

using Graph = boost::compressed_sparse_row_graph<boost::directedS>;
using Vertex = boost::graph_traits<Graph>::vertex_descriptor;
using Edge = boost::graph_traits<Graph>::edge_descriptor;

void checkMask(const LabelMask& m, const Image& flow, const std::string& what) {
  require(m.empty() || (m.width() == flow.width() && m.height() == flow.height()), ErrorCode::InvalidImage,
          kWhere,
          what + " is " + std::to_string(m.width()) + "x" + std::to_string(m.height()) + " but the flow is " +
              std::to_string(flow.width()) + "x" + std::to_string(flow.height()));
}

void checkInputs(const Image& flow, const MotionSegmentationParams& params,
                 const SegmentationInputs& inputs) {
  params.validate();
  require(!flow.empty() && flow.width() > 0 && flow.height() > 0, ErrorCode::InvalidImage, kWhere,
          "empty flow");
  require(flow.channels() == 2, ErrorCode::InvalidImage, kWhere,
          "flow must have 2 channels (u, v), got " + std::to_string(flow.channels()));
  checkMask(inputs.previous, flow, "previous mask");
  checkMask(inputs.valid, flow, "valid-pixel mask");
  for (int y = 0; y < flow.height(); ++y) {
    for (int x = 0; x < flow.width(); ++x) {
      if (!inputs.valid.empty() && !inputs.valid.at(x, y)) continue;  // never read
      require(std::isfinite(flow.at(x, y, 0)) && std::isfinite(flow.at(x, y, 1)), ErrorCode::InvalidImage,
              kWhere,
              "non-finite flow at pixel (" + std::to_string(x) + ", " + std::to_string(y) + ")" +
                  (inputs.valid.empty() ? "" : " inside the valid-pixel mask"));
    }
  }
}

// xi_motion with the direction already normalised (or null: undirected).
double likelihood(const MotionSegmentationParams& p, const Eigen::Vector2d* unit, double u, double v,
                  bool moved) {
  const double m = unit ? std::abs(u * unit->x() + v * unit->y()) : std::sqrt(u * u + v * v);
  return p.k * m * (moved ? p.alpha : 1.0);
}

// The data of the energy at one pixel and between two neighbours.
struct Terms {
  Terms(const Image& f, const MotionSegmentationParams& p, const SegmentationInputs& in)
      : flow(f),
        params(p),
        inputs(in),
        unit(p.direction ? p.direction->normalized() : Eigen::Vector2d::Zero()) {}
  const Image& flow;
  const MotionSegmentationParams& params;
  const SegmentationInputs& inputs;
  const Eigen::Vector2d unit;
  bool valid(int x, int y) const { return inputs.valid.empty() || inputs.valid.at(x, y); }
  double motion(int x, int y) const {
    if (!valid(x, y)) return 0.0;
    const bool moved = !inputs.previous.empty() && inputs.previous.at(x, y);
    return likelihood(params, params.direction ? &unit : nullptr, flow.at(x, y, 0), flow.at(x, y, 1), moved);
  }
  double neighbour(int x0, int y0, int x1, int y1) const {
    if (!valid(x0, y0) || !valid(x1, y1)) return 0.0;
    const double du = static_cast<double>(flow.at(x1, y1, 0)) - flow.at(x0, y0, 0);
    const double dv = static_cast<double>(flow.at(x1, y1, 1)) - flow.at(x0, y0, 1);
    return params.lambda * std::sqrt(du * du + dv * dv);
  }
};

}  // namespace

void MotionSegmentationParams::validate() const {
  require(std::isfinite(lambda) && lambda >= 0, ErrorCode::InvalidArgument, "MotionSegmentationParams.lambda",
          "must be a finite number >= 0");
  require(std::isfinite(k) && k > 0, ErrorCode::InvalidArgument, "MotionSegmentationParams.k",
          "must be a finite number > 0");
  require(std::isfinite(alpha) && alpha > 0, ErrorCode::InvalidArgument, "MotionSegmentationParams.alpha",
          "must be a finite number > 0 (1 turns the temporal prior off)");
  require(std::isfinite(staticLikelihood) && staticLikelihood >= 0, ErrorCode::InvalidArgument,
          "MotionSegmentationParams.staticLikelihood", "must be a finite number >= 0");
  if (direction) {
    require(direction->allFinite() && direction->norm() > 1e-12, ErrorCode::InvalidArgument,
            "MotionSegmentationParams.direction", "must be a finite, non-zero vector");
  }
}

double motionLikelihood(const MotionSegmentationParams& params, double u, double v, bool movedBefore) {
  const Eigen::Vector2d unit = params.direction ? params.direction->normalized() : Eigen::Vector2d::Zero();
  return likelihood(params, params.direction ? &unit : nullptr, u, v, movedBefore);
}

double segmentationEnergy(const Image& flow, const LabelMask& labels, const MotionSegmentationParams& params,
                          const SegmentationInputs& inputs) {
  checkInputs(flow, params, inputs);
  require(labels.width() == flow.width() && labels.height() == flow.height(), ErrorCode::InvalidImage,
          "segmentationEnergy", "labels and flow differ in size");
  const Terms t(flow, params, inputs);
  const int w = flow.width(), h = flow.height();
  double e = 0;
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      e -= labels.at(x, y) ? t.motion(x, y) : params.staticLikelihood;
      if (x + 1 < w && labels.at(x, y) != labels.at(x + 1, y)) e += t.neighbour(x, y, x + 1, y);
      if (y + 1 < h && labels.at(x, y) != labels.at(x, y + 1)) e += t.neighbour(x, y, x, y + 1);
    }
  }
  return e;
}

LabelMask flowTargetsInFrame(const Image& flow) {
  require(!flow.empty() && flow.channels() == 2, ErrorCode::InvalidImage, "flowTargetsInFrame",
          "flow must be a non-empty 2-channel image");
  LabelMask m(flow.width(), flow.height());
  for (int y = 0; y < flow.height(); ++y) {
    for (int x = 0; x < flow.width(); ++x) {
      const double tx = x + static_cast<double>(flow.at(x, y, 0)),
                   ty = y + static_cast<double>(flow.at(x, y, 1));
      // The negated form is false for NaN too.
      m.set(x, y, tx >= 0 && ty >= 0 && tx <= flow.width() - 1 && ty <= flow.height() - 1);
    }
  }
  return m;
}

MotionSegmentation segmentMotion(const Image& flow, const MotionSegmentationParams& params,
                                 const SegmentationInputs& inputs) {
  checkInputs(flow, params, inputs);
  const Terms t(flow, params, inputs);
  const int w = flow.width(), h = flow.height();
  const std::size_t n = flow.pixelCount();
  const Vertex src = n, sink = n + 1;
  auto pixel = [w](int x, int y) {
    return static_cast<Vertex>(y) * static_cast<Vertex>(w) + static_cast<Vertex>(x);
  };

  // Arcs sorted by their tail, so CSR keeps them in this order and an arc's
  // index is its position here. Per pixel: its 4 neighbours, then s, then t;
  // then all s -> x; then all t -> x. Capacities go in the same order.
  std::vector<std::pair<Vertex, Vertex>> arcs;
  std::vector<double> capacity;
  arcs.reserve(8 * n);
  capacity.reserve(8 * n);
  std::vector<double> sourceCap(n), sinkCap(n);
  double constant = 0;
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const Vertex p = pixel(x, y);
      const double d1 = -t.motion(x, y);
      const double d0 = -params.staticLikelihood;
      const double m = std::min(d0, d1);
      constant += m;
      sourceCap[p] = d0 - m;
      sinkCap[p] = d1 - m;
      const int nx[4] = {x - 1, x + 1, x, x};
      const int ny[4] = {y, y, y - 1, y + 1};
      for (int i = 0; i < 4; ++i) {
        if (nx[i] < 0 || nx[i] >= w || ny[i] < 0 || ny[i] >= h) continue;
        arcs.emplace_back(p, pixel(nx[i], ny[i]));
        capacity.push_back(t.neighbour(x, y, nx[i], ny[i]));
      }
      arcs.emplace_back(p, src);
      capacity.push_back(0.0);
      arcs.emplace_back(p, sink);
      capacity.push_back(sinkCap[p]);
    }
  }
  const std::size_t sourceBlock = arcs.size();
  for (Vertex p = 0; p < n; ++p) {
    arcs.emplace_back(src, p);
    capacity.push_back(sourceCap[p]);
  }
  const std::size_t sinkBlock = arcs.size();
  for (Vertex p = 0; p < n; ++p) {
    arcs.emplace_back(sink, p);
    capacity.push_back(0.0);
  }

  const Graph g(boost::edges_are_sorted, arcs.begin(), arcs.end(), n + 2, arcs.size());
  const std::size_t m = boost::num_edges(g);
  require(m == arcs.size(), ErrorCode::Internal, kWhere, "graph lost arcs");

  // Reverse arcs: pixel -> pixel by a search of the head's (at most 6) arcs;
  // the s and t blocks are indexed by pixel.
  std::vector<std::size_t> firstArc(n + 1);
  for (std::size_t e = arcs.size(); e-- > 0;) {
    if (arcs[e].first < n) firstArc[arcs[e].first] = e;
  }
  firstArc[n] = sourceBlock;
  std::vector<Edge> reverse(m);
  for (std::size_t e = 0; e < m; ++e) {
    const auto [from, to] = arcs[e];
    std::size_t r = 0;
    if (from == src) {
      r = firstArc[to] + (firstArc[to + 1] - firstArc[to]) - 2;  // to -> s is second to last
    } else if (from == sink) {
      r = firstArc[to] + (firstArc[to + 1] - firstArc[to]) - 1;  // to -> t is last
    } else if (to == src) {
      r = sourceBlock + from;
    } else if (to == sink) {
      r = sinkBlock + from;
    } else {
      r = firstArc[to];
      while (arcs[r].second != from) ++r;
    }
    reverse[e] = Edge(arcs[r].first, r);  // CSR keeps the arcs in input order
  }

  std::vector<double> residual(m, 0.0);
  std::vector<boost::default_color_type> color(n + 2);
  std::vector<long> distance(n + 2, 0);
  std::vector<Edge> predecessor(n + 2);
  const auto vindex = boost::get(boost::vertex_index, g);
  const auto eindex = boost::get(boost::edge_index, g);
  const double flowValue = boost::boykov_kolmogorov_max_flow(
      g, boost::make_iterator_property_map(capacity.begin(), eindex),
      boost::make_iterator_property_map(residual.begin(), eindex),
      boost::make_iterator_property_map(reverse.begin(), eindex),
      boost::make_iterator_property_map(predecessor.begin(), vindex),
      boost::make_iterator_property_map(color.begin(), vindex),
      boost::make_iterator_property_map(distance.begin(), vindex), vindex, src, sink);

  // BK leaves the source tree black: exactly the nodes still reachable from
  // s, the smallest source side of a minimum cut.
  MotionSegmentation out;
  out.mask = LabelMask(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) out.mask.set(x, y, color[pixel(x, y)] == boost::black_color);
  out.movingPixels = out.mask.count();
  out.maxFlow = flowValue;
  out.energy = segmentationEnergy(flow, out.mask, params, inputs);
  // Max-flow = min-cut: the labelling's energy must equal the flow plus the
  // constant; anything else is a solver or graph-construction bug.
  double total = 0;
  for (double c : capacity) total += c;
  require(std::abs(out.energy - (flowValue + constant)) <= 1e-9 * (total + std::abs(constant) + 1.0),
          ErrorCode::Internal, kWhere, "the cut does not match the maximum flow");
  return out;
}

}  // namespace strand::motion
