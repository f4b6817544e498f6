#include "strand/cli/value_stats.hpp"

#include <algorithm>
#include <cmath>

#include "strand/error.hpp"

namespace strand::cli {
namespace {

float rank(std::vector<float>& values, double q) {
  const std::size_t k =
      std::min(values.size() - 1, static_cast<std::size_t>(q * static_cast<double>(values.size())));
  std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(k), values.end());
  return values[k];
}

}  // namespace

ValueStats valueStats(const Image& image) {
  require(image.channels() == 1 && image.pixelCount() > 0, ErrorCode::Internal, "valueStats",
          "expected a non-empty 1-channel image");
  std::vector<float> v(image.data(), image.data() + image.pixelCount());
  ValueStats s;
  const auto [lo, hi] = std::minmax_element(v.begin(), v.end());
  s.min = *lo;
  s.max = *hi;
  s.p50 = rank(v, 0.5);
  s.p99 = rank(v, 0.99);
  return s;
}

ValueStats sequenceStats(const std::vector<ValueStats>& frames) {
  ValueStats s;
  if (frames.empty()) return s;
  std::vector<float> p50, p99;
  s.min = frames.front().min;
  s.max = frames.front().max;
  for (const ValueStats& f : frames) {
    s.min = std::min(s.min, f.min);
    s.max = std::max(s.max, f.max);
    p50.push_back(f.p50);
    p99.push_back(f.p99);
  }
  s.p50 = rank(p50, 0.5);
  s.p99 = rank(p99, 0.5);
  return s;
}

io::Json toJson(const ValueStats& stats) {
  return {{"min", io::jsonFloat(stats.min)},
          {"max", io::jsonFloat(stats.max)},
          {"p50", io::jsonFloat(stats.p50)},
          {"p99", io::jsonFloat(stats.p99)}};
}

FlowMagnitude flowMagnitude(const Image& flow) {
  require(flow.channels() == 2, ErrorCode::Internal, "flowMagnitude", "expected a 2-channel flow");
  FlowMagnitude m;
  double sum = 0;
  for (std::size_t i = 0; i < flow.pixelCount(); ++i) {
    const double r = std::hypot(flow.data()[2 * i], flow.data()[2 * i + 1]);
    sum += r;
    m.max = std::max(m.max, r);
  }
  m.mean = flow.pixelCount() ? sum / static_cast<double>(flow.pixelCount()) : 0.0;
  return m;
}

io::Json timingsJson(const std::vector<Timing>& timings) {
  io::Json j = io::Json::object();
  for (const Timing& t : timings) j[t.label] = t.ms;
  return j;
}

}  // namespace strand::cli
