// strand_thread_iteration_bench: time of the thread tracker's curve
// iteration per frame (tracking/thread_iteration.hpp), given the segmented
// images (cpu backend, outside the timing), at 320x240 and 640x480: the
// pulled thread from the previous frame's true curve (a tracking step), and
// the Eq. 3.20 pattern from a perturbed curve. Google Benchmark;
// --benchmark_format=json for JSON (docs/thread-tracking.md, "Curve
// iteration").
#include <benchmark/benchmark.h>

#include <cmath>

#include "strand/device.hpp"
#include "strand/eval/synthetic_thread.hpp"
#include "strand/io/convert.hpp"
#include "strand/segmentation.hpp"
#include "strand/tracking/thread_fit.hpp"
#include "strand/tracking/thread_iteration.hpp"

using namespace strand;

namespace {

struct Fields {
  Image left, right;
};

Fields segmentPair(const eval::StereoPicture& pair) {
  DeviceRequest r;
  r.backend = "cpu";
  auto backend = createBackend(r);
  FrangiParams frangi;
  frangi.sigmas = {1.0f, 1.5f};
  frangi.cAuto = true;
  frangi.polarity = Polarity::Dark;
  return {segment(*backend, io::toGrey(pair.left), frangi).direction,
          segment(*backend, io::toGrey(pair.right), frangi).direction};
}

eval::ThreadSceneOptions options(int width) {
  eval::ThreadSceneOptions o;
  o.width = width;
  o.height = width * 3 / 4;
  o.diameterMm = 1.5;
  return o;
}

void run(benchmark::State& state, const eval::ThreadScene& scene, const tracking::ThreadCurve& start,
         int frame) {
  const Fields f = segmentPair(scene.render(frame));
  // A tracker keeps V_cl from the frame it initialised on.
  tracking::ThreadIterationOptions o;
  o.cutoff = tracking::iterate(start, f.left, f.right, scene.rig()).views[0].cutoff;
  long iterations = 0, frames = 0;
  for (auto _ : state) {
    const tracking::ThreadIterationResult r = tracking::iterate(start, f.left, f.right, scene.rig(), o);
    benchmark::DoNotOptimize(r.curve.controlCount());
    iterations += r.iterations;
    ++frames;
  }
  state.counters["iterations_per_frame"] = static_cast<double>(iterations) / static_cast<double>(frames);
  state.counters["control_points"] = start.controlCount();
}

void BM_TrackingStepPulled(benchmark::State& state) {
  const eval::ThreadScene scene(eval::ThreadCase::Pulled, options(static_cast<int>(state.range(0))));
  run(state, scene, scene.threads(9).at(0), 10);
}

void BM_PatternFromPerturbed(benchmark::State& state) {
  const eval::ThreadScene scene(eval::ThreadCase::Pattern, options(static_cast<int>(state.range(0))));
  const tracking::ThreadCurve truth = scene.threads(0).at(0);
  Eigen::Matrix3Xd c = truth.controlPoints();
  for (Eigen::Index i = 0; i < c.cols(); ++i) {
    const double s = static_cast<double>(i);
    c.col(i) += 1.2 * Eigen::Vector3d(std::sin(0.9 * s), std::cos(0.7 * s), 0.5 * std::sin(0.5 * s + 1.0));
  }
  const tracking::ThreadCurve moved(c, truth.knots());
  const tracking::ThreadCurve start =
      tracking::fitThreadCurve(moved.pointsEvery(1.0), static_cast<int>(std::lround(moved.length() / 8.0)))
          .curve;
  run(state, scene, start, 0);
}

}  // namespace

BENCHMARK(BM_TrackingStepPulled)->Arg(320)->Arg(640)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PatternFromPerturbed)->Arg(320)->Arg(640)->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
