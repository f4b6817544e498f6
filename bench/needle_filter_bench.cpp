// strand_needle_filter_bench: filter updates per second of the needle fusion
// EKF (host/tracking needle_filter), history rewinds included. The stream is
// the tracker's: kinematics at 100 Hz arriving 5 ms late, two image detectors
// at 30 Hz arriving 40–100 ms late (so most of their arrivals rewind the
// history), 0.5 s of history. Google Benchmark; --benchmark_format=json for
// JSON.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <random>
#include <vector>

#include "strand/tracking/needle/needle_filter.hpp"

using namespace strand::tracking::needle;

namespace {

struct Delivery {
  Measurement m;
  double tArrival;
};

// `seconds` of measurements of a constant-speed insertion, in arrival order.
std::vector<Delivery> stream(double seconds, double lateMin, double lateMax) {
  std::mt19937 rng(1);
  std::normal_distribution<double> n(0.0, 1.0);
  std::uniform_real_distribution<double> late(lateMin, lateMax);
  std::vector<Delivery> out;
  auto add = [&](int source, double t, double s, double delay) {
    NeedleLine line{
        {60.0 + s * n(rng), 20.0 + s * n(rng)}, 0.7 + 0.01 * s * n(rng), 10.0 + 40.0 * t + s * n(rng)};
    const MeasurementCovariance R = Eigen::Vector4d(s * s, s * s, 1e-4 * s * s, s * s).asDiagonal();
    out.push_back({measurementFromLine(source, t, line, R), t + delay});
  };
  for (int k = 0; k * 0.01 < seconds; ++k) add(0, k * 0.01, 2.0, std::min(0.005, lateMax));
  for (int k = 0; k / 30.0 < seconds; ++k) {
    add(1, k / 30.0 + 0.002, 1.0, late(rng));
    add(2, k / 30.0 + 0.004, 4.0, late(rng));
  }
  std::stable_sort(out.begin(), out.end(),
                   [](const Delivery& a, const Delivery& b) { return a.tArrival < b.tArrival; });
  return out;
}

void runStream(benchmark::State& state, const std::vector<Delivery>& deliveries) {
  std::size_t rewinds = 0, updates = 0;
  for (auto _ : state) {
    NeedleFilter filter;
    for (const auto& d : deliveries) filter.add(d.m);
    benchmark::DoNotOptimize(filter.latest().x);
    rewinds += filter.counters().rewinds;
    updates += deliveries.size();
  }
  state.SetItemsProcessed(static_cast<int64_t>(updates));
  state.counters["updates_per_s"] =
      benchmark::Counter(static_cast<double>(updates), benchmark::Counter::kIsRate);
  state.counters["rewind_fraction"] = static_cast<double>(rewinds) / static_cast<double>(updates);
}

// The tracker's stream: detectors 40–100 ms late.
void BM_NeedleFilterDelayedStream(benchmark::State& state) {
  runStream(state, stream(10.0, 0.04, 0.1));
}

// The same measurements with no delay (capture order): no rewinds, the plain
// EKF cost.
void BM_NeedleFilterInOrderStream(benchmark::State& state) {
  runStream(state, stream(10.0, 0.0, 0.0));
}

// Publishing: one 100 Hz prediction from the history.
void BM_NeedleFilterPredict(benchmark::State& state) {
  NeedleFilter filter;
  for (const auto& d : stream(2.0, 0.04, 0.1)) filter.add(d.m);
  double t = filter.historyStart();
  const double end = filter.latest().t;
  for (auto _ : state) {
    benchmark::DoNotOptimize(filter.predict(t).x);
    t += 0.001;
    if (t > end) t = filter.historyStart();
  }
  state.SetItemsProcessed(state.iterations());
}

}  // namespace

BENCHMARK(BM_NeedleFilterDelayedStream)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_NeedleFilterInOrderStream)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_NeedleFilterPredict)->Unit(benchmark::kNanosecond)->UseRealTime();

BENCHMARK_MAIN();
