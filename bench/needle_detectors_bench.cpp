// strand_needle_detectors_bench: time per frame of the needle detectors
// (host/tracking: probabilistic Hough, weighted RANSAC) at 480x480 on the
// generator's default sequence (a bent needle, curvature 4e-4/px), frames
// cycling through 30..120 with the previous frame and the nominal
// kinematics, as the tracker calls them. Host code (OpenCV + Eigen), so one
// cpu number per detector. Google Benchmark; --benchmark_format=json for
// JSON.
#include <benchmark/benchmark.h>

#include <vector>

#include "strand/eval/synthetic_ultrasound.hpp"
#include "strand/tracking/needle/hough_detector.hpp"
#include "strand/tracking/needle/kinematics.hpp"
#include "strand/tracking/needle/weighted_ransac_detector.hpp"

using namespace strand;
using namespace strand::tracking::needle;

namespace {

struct Frame {
  cv::Mat image, previous;
  NeedleLine kinematic;
  NeedleDetection hough;
};

const std::vector<Frame>& frames() {
  static const std::vector<Frame> all = [] {
    eval::NeedleSceneOptions o;  // 480x480, 30 fps
    const eval::NeedleScene scene(o);
    std::vector<Frame> out;
    for (int f = 30; f <= 120; f += 10) {
      Frame fr{scene.render(f),
               scene.render(f - 1),
               kinematicLine(scene.nominalParams(), scene.truth(f).feedback, scene.entryRow()),
               {}};
      fr.hough = detectNeedleHough(fr.image, fr.previous, fr.kinematic);
      out.push_back(std::move(fr));
    }
    return out;
  }();
  return all;
}

void BM_NeedleHough(benchmark::State& state) {
  const auto& all = frames();
  std::size_t i = 0, found = 0;
  for (auto _ : state) {
    const Frame& f = all[i++ % all.size()];
    const NeedleDetection d = detectNeedleHough(f.image, f.previous, f.kinematic);
    found += d.ok ? 1 : 0;
    benchmark::DoNotOptimize(d.tip);
  }
  state.counters["fps"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["found"] = static_cast<double>(found) / static_cast<double>(state.iterations());
}

void BM_NeedleWeightedRansac(benchmark::State& state) {
  const auto& all = frames();
  std::size_t i = 0, found = 0;
  for (auto _ : state) {
    const Frame& f = all[i++ % all.size()];
    const NeedleDetection d = detectNeedleWeightedRansac(f.image, f.previous, f.kinematic, {}, f.hough);
    found += d.ok && !d.fellBack ? 1 : 0;
    benchmark::DoNotOptimize(d.tip);
  }
  state.counters["fps"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["curve"] = static_cast<double>(found) / static_cast<double>(state.iterations());
}

// What the thesis' curved-needle tracker runs per frame: Hough, then
// weighted RANSAC with the line as band and fallback.
void BM_NeedleHoughThenRansac(benchmark::State& state) {
  const auto& all = frames();
  std::size_t i = 0;
  for (auto _ : state) {
    const Frame& f = all[i++ % all.size()];
    const NeedleDetection line = detectNeedleHough(f.image, f.previous, f.kinematic);
    const NeedleDetection d = detectNeedleWeightedRansac(f.image, f.previous, f.kinematic, {}, line);
    benchmark::DoNotOptimize(d.tip);
  }
  state.counters["fps"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

}  // namespace

BENCHMARK(BM_NeedleHough)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_NeedleWeightedRansac)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_NeedleHoughThenRansac)->Unit(benchmark::kMillisecond)->UseRealTime();

BENCHMARK_MAIN();
