#include "strand/eval/frame_bench_inputs.hpp"

#include <algorithm>

#include "strand/error.hpp"
#include "strand/io/frame_source.hpp"

namespace strand::eval {

void FrameBenchInputs::reject(const std::string& what) const {
  throw Error(ErrorCode::InvalidArgument, "--input",
              "benchmark " + bench_ + " needs " + what +
                  ", which camera frames do not give; --input feeds the benchmarks that take frames "
                  "(frangi, blur, segment, flow)");
}

const Image& FrameBenchInputs::current(int width, int height) const {
  require(current_ != nullptr, ErrorCode::Internal, "FrameBenchInputs", "no frame set before the build");
  require(current_->width() == width && current_->height() == height, ErrorCode::Internal, "FrameBenchInputs",
          "the benchmark asked for another size than the frames'");
  return *current_;
}

Image FrameBenchInputs::scene(int width, int height) {
  return current(width, height);
}

std::map<std::string, Image> FrameBenchInputs::movingPair(int width, int height) {
  wantsPairs_ = true;
  const Image& image = current(width, height);
  // The first build of a pair benchmark may come before a second frame: it
  // then only learns that the benchmark wants pairs.
  return {{"previous", previous_ ? *previous_ : image}, {"image", image}};
}

BenchFrames readBenchFrames(const std::string& input, int maxFrames, const io::GreyOptions& grey) {
  require(maxFrames >= 1, ErrorCode::InvalidArgument, "bench", "at least one frame must be read");
  io::SourceOptions options;
  options.queueCapacity = 0;  // read here, before any timing
  auto source = io::openSource(input, options);
  BenchFrames out;
  out.input = input;
  out.kind = io::toString(source->info().kind);
  while (static_cast<int>(out.frames.size()) < maxFrames) {
    auto frame = source->next();
    if (!frame) break;
    out.frames.push_back(frame->grey(grey));
  }
  require(!out.frames.empty(), ErrorCode::Io, input, "holds no frame");
  return out;
}

StageBenchResult benchStageOnFrames(Backend& backend, const StageBenchConfig& config,
                                    const BenchFrames& frames) {
  const BenchEntry& bench = findBench(config.stage);
  require(!frames.frames.empty(), ErrorCode::Io, frames.input, "holds no frame");
  StageBenchConfig cfg = config;
  cfg.width = frames.frames.front().width();
  cfg.height = frames.frames.front().height();
  FrameBenchInputs inputs(config.stage);
  const BenchRequest request{cfg.width, cfg.height, &cfg.params, &inputs};
  inputs.setFrames(nullptr, frames.frames.front());
  BenchCase first = bench.build(request);
  const int n = static_cast<int>(frames.frames.size());
  // The inputs of each distinct frame (or pair), built by the benchmark itself
  // so that its ports get the frames it asked for.
  std::vector<std::map<std::string, Image>> perFrame;
  if (inputs.wantsPairs()) {
    require(n >= 2, ErrorCode::InvalidArgument, "--input",
            "benchmark " + cfg.stage + " takes consecutive frame pairs; " + frames.input + " has one frame");
    for (int i = 0; i + 1 < n; ++i) {
      inputs.setFrames(&frames.frames[i], frames.frames[i + 1]);
      perFrame.push_back(bench.build(request).inputs);
    }
  } else {
    perFrame.push_back(first.inputs);
    for (int i = 1; i < n; ++i) {
      inputs.setFrames(nullptr, frames.frames[i]);
      perFrame.push_back(bench.build(request).inputs);
    }
  }
  const int used = static_cast<int>(perFrame.size());
  StageBenchResult r = runBenchCase(backend, std::move(first), cfg, std::move(perFrame));
  r.input = frames.input;
  r.inputKind = frames.kind;
  r.inputFrames = inputs.wantsPairs() ? used + 1 : used;
  return r;
}

}  // namespace strand::eval
