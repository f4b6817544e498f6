// strand_microbench: Google Benchmark comparison of the cpu backend's Frangi
// against the OpenCV-composed baseline (sepFilter2D x3 + eigen loop), at
// 640x480, one scale (sigma 2). Wall time (UseRealTime): the cpu backend is
// multi-threaded.
#include <benchmark/benchmark.h>

#include <opencv2/core.hpp>

#include "opencv_baseline.hpp"
#include "strand/device.hpp"
#include "strand/eval/synthetic_scene.hpp"
#include "strand/io/convert.hpp"
#include "strand/pipeline.hpp"
#include "strand/segmentation.hpp"
#include "strand/stages.hpp"

namespace {

constexpr int kWidth = 640, kHeight = 480;

const strand::Image& scene() {
  static const strand::Image img = strand::io::toGrey(strand::eval::makeSutureScene(kWidth, kHeight, 11));
  return img;
}

strand::FrangiParams oneScale() {
  strand::FrangiParams p;
  p.sigmas = {2.0f};
  return p;
}

std::unique_ptr<strand::Backend> cpuBackend() {
  strand::DeviceRequest req;
  req.backend = "cpu";
  return strand::createBackend(req);
}

void setPixels(benchmark::State& state) {
  state.SetItemsProcessed(state.iterations() * kWidth * kHeight);
  state.counters["Mpix/s"] = benchmark::Counter(
      static_cast<double>(state.iterations()) * kWidth * kHeight / 1e6, benchmark::Counter::kIsRate);
}

// The engine's way for a stream: one pipeline, one frame in flight, V read back.
void BM_CpuPipelineFrangi(benchmark::State& state) {
  auto backend = cpuBackend();
  strand::PipelineOptions opt;
  opt.framesInFlight = 1;
  opt.warmupFrames = 0;
  opt.readback = {"vesselness"};
  strand::Pipeline p(*backend, kWidth, kHeight, opt);
  p.add(strand::makeFrangiStage(oneScale()));
  benchmark::DoNotOptimize(p.wait(p.submit(scene())));  // allocate the slot
  for (auto _ : state) {
    auto r = p.wait(p.submit(scene()));
    benchmark::DoNotOptimize(r.outputs);
  }
  setPixels(state);
}

// One strand::segment call: builds a pipeline, uploads, reads V, direction
// and scale back each time.
void BM_CpuSegmentCall(benchmark::State& state) {
  auto backend = cpuBackend();
  const strand::FrangiParams params = oneScale();
  for (auto _ : state) {
    auto r = strand::segment(*backend, scene(), params);
    benchmark::DoNotOptimize(r.vesselness.data());
  }
  setPixels(state);
}

void BM_OpenCvBaselineFrangi(benchmark::State& state) {
  const cv::Mat src = strand::io::toMat(scene());
  const strand::FrangiParams params = oneScale();
  auto scratch = strand::bench::prepareBaseline(params);
  cv::Mat v;
  for (auto _ : state) {
    strand::bench::opencvBaselineFrangi(src, params, scratch, v);
    benchmark::DoNotOptimize(v.data);
  }
  setPixels(state);
}

BENCHMARK(BM_CpuPipelineFrangi)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_CpuSegmentCall)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_OpenCvBaselineFrangi)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
