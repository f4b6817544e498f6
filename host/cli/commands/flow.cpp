// strand flow FRAME1 FRAME2 OUT.flo [--backend ...] [flow options] [--visualize OUT.png]
// strand flow INPUT OUTDIR: consecutive pairs of a sequence, one .flo each.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "strand/cli/commands.hpp"
#include "strand/cli/flow_pairs.hpp"
#include "strand/cli/progress.hpp"
#include "strand/cli/value_stats.hpp"
#include "strand/error.hpp"
#include "strand/eval/stage_params_json.hpp"
#include "strand/io/atomic_file.hpp"
#include "strand/io/distinct_paths.hpp"
#include "strand/io/flo_io.hpp"
#include "strand/io/flow_visualize.hpp"
#include "strand/io/image_io.hpp"
#include "strand/io/input.hpp"
#include "strand/io/json.hpp"
#include "strand/io/output_folder.hpp"
#include "strand/io/picture_sink.hpp"
#include "strand/pipeline.hpp"

namespace strand::cli {
namespace {

bool endsWith(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

struct FlowArgs {
  std::optional<std::string> frame1, frame2, out, visualize;
  DeviceRequest device;
  FlowOptions flow;
  SequenceOptions sequence;
  int channel = -1;
};

io::Json parametersJson(const FlowParams& p, const Backend& backend, const std::string& input) {
  io::Json j;
  j["input"] = input;
  j["backend"] = toString(backend.kind());
  j["device"] = backend.info().name;
  j.update(eval::stageParamsJson("optical_flow", p));
  return j;
}

// A pair in the pipeline: frame -> next.
int runFlowSequence(const FlowArgs& args) {
  namespace fs = std::filesystem;
  const std::string input = *args.frame1;
  const SequenceOptions& seq = args.sequence;
  const bool images = !seq.noImages;
  const std::optional<std::string> outDir = args.frame2;
  require(!images || outDir, ErrorCode::InvalidArgument, "flow",
          "expected INPUT OUTDIR (strand flow INPUT OUTDIR [options]), or --no-images");
  require(!args.visualize, ErrorCode::InvalidArgument, "--visualize",
          "writes one picture for FRAME1 FRAME2 OUT.flo; for a sequence use --overlay");
  const FlowParams params = args.flow.params();
  io::GreyOptions grey;
  grey.channel = args.channel;
  require(!isSingleImageInput(input), ErrorCode::InvalidArgument, input,
          "flow needs at least two frames: give FRAME1 FRAME2 OUT.flo, or a folder, glob or video");
  if (images) io::ensureOutputFolder(*outDir, "OUTDIR");
  auto source = io::openSource(input, seq.source());
  std::unique_ptr<io::PictureSink> overlay;
  if (seq.overlay)
    overlay = io::openPictureSink(*seq.overlay, seq.overlayFps(source->info()), "flow", "--overlay");
  auto backend = openBackend(args.device);

  const std::optional<int> frames = source->info().frames;
  Progress progress(stderr, Progress::modeForStderr(seq.quiet), "flow",
                    frames ? std::optional<int>(std::max(0, *frames - 1)) : std::nullopt,
                    Progress::steadyClock(), 1.0, "pair");
  double meanSum = 0, peak = 0;
  int done = 0;
  const auto clock = Progress::steadyClock();
  const double t0 = clock();
  FlowPairOptions pairOptions;
  pairOptions.grey = grey;
  pairOptions.command = "flow";
  pairOptions.rangeGiven = seq.frames.has_value();
  const FlowPairStream stream =
      streamFlowPairs(*source, *backend, params, pairOptions, [&](FlowPair& p, FrameResult& r) {
        const Image& flow = r.outputs.at("flow");
        if (images)
          io::writeFlo((fs::path(*outDir) / io::frameFileName(p.frame, "flow", ".flo")).string(), flow);
        if (overlay) overlay->write(io::flowColourWheel(flow), p.frame);
        const FlowMagnitude m = flowMagnitude(flow);
        meanSum += m.mean;
        peak = std::max(peak, m.max);
        if (seq.json) {
          io::Json j;
          j["record"] = "pair";
          j["frame"] = p.frame;
          j["next"] = p.next;
          j["timestamp_ms"] = p.timestampMs;
          j["mean_px"] = m.mean;
          j["max_px"] = m.max;
          j["ms"] = timingsJson(r.stageTimes);
          std::printf("%s\n", io::dumpJson(j).c_str());
        }
        progress.update(++done);
      });
  const int pairs = stream.pairs, width = stream.width, height = stream.height;
  progress.finish(pairs);
  if (overlay) overlay->close();
  const double seconds = clock() - t0;
  const double mean = meanSum / pairs;
  if (seq.json) {
    io::Json j;
    j["record"] = "summary";
    j["pairs"] = pairs;
    j["width"] = width;
    j["height"] = height;
    j.update(parametersJson(params, *backend, input));
    j["mean_px"] = mean;
    j["max_px"] = peak;
    j["fps"] = seconds > 0 ? pairs / seconds : 0.0;
    std::printf("%s\n", io::dumpJson(j).c_str());
  } else {
    std::printf("%s: %d pairs, %dx%d on %s (%s), %.1f pairs/s, mean |w| %.3f px, max %.3f px%s%s\n",
                input.c_str(), pairs, width, height, toString(backend->kind()), backend->info().name.c_str(),
                seconds > 0 ? pairs / seconds : 0.0, mean, peak, images ? " -> " : "",
                images ? outDir->c_str() : "");
  }
  return 0;
}

int runFlowPair(const FlowArgs& args) {
  require(args.frame1 && args.frame2 && args.out, ErrorCode::InvalidArgument, "flow",
          "expected FRAME1 FRAME2 OUT.flo (strand flow FRAME1 FRAME2 OUT.flo [options])");
  const std::string in1 = *args.frame1, in2 = *args.frame2, out = *args.out;
  require(endsWith(out, ".flo"), ErrorCode::InvalidArgument, out, "the flow output must be a .flo file");
  const FlowParams params = args.flow.params();
  io::GreyOptions grey;
  grey.channel = args.channel;
  const Image a = io::readGrey(in1, grey), b = io::readGrey(in2, grey);
  require(a.width() == b.width() && a.height() == b.height(), ErrorCode::InvalidImage, "flow",
          "the frames differ in size: " + in1 + " is " + std::to_string(a.width()) + "x" +
              std::to_string(a.height()) + ", " + in2 + " is " + std::to_string(b.width()) + "x" +
              std::to_string(b.height()));
  params.validate(a.width(), a.height());
  auto backend = openBackend(args.device);
  const auto t0 = std::chrono::steady_clock::now();
  const Image flow = estimateFlow(*backend, a, b, params);
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  io::OutputGroup outputs;  // every output is written before any replaces an older file
  io::writeFlo(out, flow);
  if (args.visualize) io::writePicture(*args.visualize, io::flowColourWheel(flow));
  if (args.sequence.overlay) io::writePicture(*args.sequence.overlay, io::flowColourWheel(flow));
  outputs.commit();
  const FlowMagnitude m = flowMagnitude(flow);
  if (args.sequence.json) {
    io::Json j = parametersJson(params, *backend, in1);
    j["next"] = in2;
    j["output"] = out;
    j["width"] = a.width();
    j["height"] = a.height();
    j["ms"] = ms;
    j["mean_px"] = m.mean;
    j["max_px"] = m.max;
    std::printf("%s\n", io::dumpJson(j).c_str());
    return 0;
  }
  std::printf("%s -> %s: %dx%d on %s (%s), %.1f ms, mean |w| %.3f px, max %.3f px -> %s\n", in1.c_str(),
              in2.c_str(), a.width(), a.height(), toString(backend->kind()), backend->info().name.c_str(), ms,
              m.mean, m.max, out.c_str());
  return 0;
}

int runFlow(const FlowArgs& args) {
  // FRAME1 FRAME2 OUT.flo as always; FRAME1 FRAME2 alone keeps its error.
  const bool pair =
      args.out || (args.frame2 && io::isImageFile(*args.frame2)) || (!args.frame2 && !args.sequence.noImages);
  // A sequence's outputs are folders of distinctly named files and may share one.
  io::requireDistinctOutputs(
      {{"FRAME1", args.frame1}, {"FRAME2", args.out ? args.frame2 : std::nullopt}},
      {{"OUT.flo", args.out}, {"--visualize", args.visualize}, {"--overlay", args.sequence.overlay}}, !pair);
  return pair ? runFlowPair(args) : runFlowSequence(args);
}

}  // namespace

Command addFlow(CLI::App& strand) {
  CLI::App* app = strand.add_subcommand("flow", "dense Brox 2004 optical flow (u right, v down)");
  auto args = std::make_shared<FlowArgs>();
  addText(*app, "FRAME1", args->frame1,
          "the first frame; or INPUT, a sequence: folder, glob, video, camera:N")
      ->type_name("");
  addText(*app, "FRAME2", args->frame2,
          "the second frame, of the same size; or OUTDIR for a sequence: frame_NNNNNN_flow.flo per pair, "
          "named by its first frame")
      ->type_name("");
  addText(*app, "OUT.flo", args->out, "the flow from FRAME1 to FRAME2 (Middlebury .flo)")->type_name("");
  addBackendOptions(*app, args->device);
  addChannelOption(*app, args->channel);
  addMaxPixelsOption(*app);
  addText(*app, "--visualize", args->visualize, "also write the flow as a colour-wheel picture")
      ->type_name("OUT.png");
  addFlowOptions(*app, args->flow);
  addSequenceOptions(
      *app, args->sequence,
      "the flow as a colour wheel: a .avi/.mp4/.mkv video or a folder of PNGs; for a pair a .png");
  return {app, [args] { return runFlow(*args); }};
}

}  // namespace strand::cli
