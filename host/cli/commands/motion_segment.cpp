// strand motion-segment FRAME1 FRAME2 OUT_MASK.png [options]
// strand motion-segment INPUT OUTDIR [options]: every consecutive pair of a
// sequence, one mask each.
// Chen's tissue-motion needle localisation (thesis section 4.1.3): Brox flow
// -> robust global affine motion removed -> min-cut moving/static mask ->
// principal axis and tip.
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
#include "strand/frames_in_flight.hpp"
#include "strand/io/atomic_file.hpp"
#include "strand/io/distinct_paths.hpp"
#include "strand/io/image_io.hpp"
#include "strand/io/json.hpp"
#include "strand/io/output_folder.hpp"
#include "strand/io/picture_sink.hpp"
#include "strand/motion/affine_motion.hpp"
#include "strand/motion/motion_overlay.hpp"
#include "strand/motion/motion_segmentation.hpp"
#include "strand/motion/region_axis.hpp"
#include "strand/optical_flow.hpp"
#include "strand/pipeline.hpp"
#include "strand/stage_registry.hpp"

namespace strand::cli {
namespace {

using Clock = std::chrono::steady_clock;
double msSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

io::Json vec(const Eigen::Vector2d& v) {
  return io::Json::array({v.x(), v.y()});
}

struct MotionSegmentArgs {
  std::optional<std::string> frame1, frame2, mask, direction, previous, flowOut, residualOut;
  motion::MotionSegmentationParams seg;  // lambda and k; alpha is temporalAlpha
  std::optional<float> temporalAlpha;
  DeviceRequest device;
  FlowOptions flow;
  SequenceOptions sequence;
  int channel = -1;
};

// Everything after the flow, for one pair: the same for the two-image form
// and for every pair of a sequence.
struct PairAnalysis {
  motion::AffineFitResult affine;
  Image residual;
  motion::MotionSegmentation seg;
  motion::RegionAxis axis;
  double affineMs = 0, segMs = 0, axisMs = 0;
};

PairAnalysis analysePair(const Image& flow, const motion::MotionSegmentationParams& seg,
                         const motion::LabelMask& previous) {
  PairAnalysis p;
  // A pixel whose flow leaves the frame has no match in frame 2; its flow
  // is the method's extrapolation (often large at the borders), so it takes
  // part in neither the affine fit nor the segmentation.
  const auto t1 = Clock::now();
  const motion::LabelMask valid = motion::flowTargetsInFrame(flow);
  p.affine = motion::fitAffineMotion(flow, {}, valid);
  p.residual = motion::subtractAffine(flow, p.affine.motion);
  p.affineMs = msSince(t1);

  const auto t2 = Clock::now();
  p.seg = motion::segmentMotion(p.residual, seg, {previous, valid});
  p.segMs = msSince(t2);

  // The axis is oriented towards the insertion direction when given, else
  // towards the mean residual flow of the region (the tissue is dragged
  // along the insertion).
  const auto t3 = Clock::now();
  Eigen::Vector2d reference = Eigen::Vector2d::Zero();
  if (seg.direction) {
    reference = *seg.direction;
  } else {
    for (int y = 0; y < p.residual.height(); ++y)
      for (int x = 0; x < p.residual.width(); ++x)
        if (p.seg.mask.at(x, y)) reference += Eigen::Vector2d(p.residual.at(x, y, 0), p.residual.at(x, y, 1));
  }
  p.axis = motion::regionAxis(p.seg.mask, reference);
  p.axisMs = msSince(t3);
  return p;
}

// --direction, --lambda, --k and --temporal-alpha as segmentation parameters.
motion::MotionSegmentationParams segmentationParams(const MotionSegmentArgs& args) {
  motion::MotionSegmentationParams seg = args.seg;
  if (args.temporalAlpha) seg.alpha = *args.temporalAlpha;
  if (const auto& d = args.direction) {
    const std::vector<float> xy = parseFloatList(*d, "--direction");
    require(xy.size() == 2, ErrorCode::InvalidArgument, "--direction", "expected dx,dy (two numbers)");
    require(std::hypot(xy[0], xy[1]) > 0, ErrorCode::InvalidArgument, "--direction", "must not be zero");
    seg.direction = Eigen::Vector2d(xy[0], xy[1]).normalized();
  }
  seg.validate();
  return seg;
}

io::Json segmentationJson(const motion::MotionSegmentationParams& seg) {
  io::Json sj = io::Json::object();
  sj["mode"] = seg.direction ? "directed" : "undirected";
  if (seg.direction) sj["direction"] = vec(*seg.direction);
  sj["lambda"] = seg.lambda;
  sj["k"] = seg.k;
  sj["alpha"] = seg.alpha;
  return sj;
}

io::Json affineJson(const motion::AffineFitResult& affine) {
  io::Json aj = io::Json::object();
  aj["a"] = affine.motion.a;
  aj["valid_pixels"] = affine.validPixels;
  aj["inlier_fraction"] = affine.inlierFraction;
  aj["scale_px"] = affine.scale;
  aj["iterations"] = affine.iterations();
  aj["huber_iterations"] = affine.huberIterations;
  aj["tukey_iterations"] = affine.tukeyIterations;
  aj["converged"] = affine.converged;
  return aj;
}

// Image axes: x right, y down, so a positive angle turns clockwise on screen.
double angleDegrees(const Eigen::Vector2d& d) {
  return std::atan2(d.y(), d.x()) * 180.0 / 3.14159265358979323846;
}

void requireTiffPath(const std::optional<std::string>& p, const char* option) {
  if (!p) return;
  const auto ext = std::filesystem::path(*p).extension();
  require(ext == ".tif" || ext == ".tiff", ErrorCode::InvalidArgument, option,
          "must be a .tif or .tiff file");
}

int runMotionSegmentPair(const MotionSegmentArgs& args) {
  require(args.frame1 && args.frame2 && args.mask, ErrorCode::InvalidArgument, "motion-segment",
          "expected FRAME1 FRAME2 OUT_MASK.png (strand motion-segment FRAME1 FRAME2 OUT_MASK.png [options]), "
          "or INPUT OUTDIR for a sequence");
  const std::string frame1Path = *args.frame1, frame2Path = *args.frame2, maskPath = *args.mask;
  // Check everything cheap before the flow, so a typo costs nothing.
  require(std::filesystem::path(maskPath).extension() == ".png", ErrorCode::InvalidArgument, maskPath,
          "the mask output must be a .png file");
  requireTiffPath(args.flowOut, "--flow-out");
  requireTiffPath(args.residualOut, "--residual-out");
  const motion::MotionSegmentationParams seg = segmentationParams(args);
  require(!args.temporalAlpha || args.previous, ErrorCode::InvalidArgument, "--temporal-alpha",
          "needs --previous MASK (the previous frame's moving-pixel mask)");
  io::GreyOptions grey;
  grey.channel = args.channel;

  const Image frame1 = io::readGrey(frame1Path, grey), frame2 = io::readGrey(frame2Path, grey);
  require(frame1.width() == frame2.width() && frame1.height() == frame2.height(), ErrorCode::InvalidImage,
          "motion-segment",
          "frames differ in size: " + std::to_string(frame1.width()) + "x" + std::to_string(frame1.height()) +
              " vs " + std::to_string(frame2.width()) + "x" + std::to_string(frame2.height()));
  motion::LabelMask previous;
  if (const auto& p = args.previous) {
    previous = motion::readMaskPicture(*p);
    require(previous.width() == frame1.width() && previous.height() == frame1.height(),
            ErrorCode::InvalidImage, *p, "previous mask must have the frames' size");
  }
  const FlowParams flowParams = args.flow.params();
  flowParams.validate(frame1.width(), frame1.height());
  auto backend = openBackend(args.device);

  const auto t0 = Clock::now();
  const Image flow = estimateFlow(*backend, frame1, frame2, flowParams);
  const double flowMs = msSince(t0);
  const PairAnalysis p = analysePair(flow, seg, previous);
  const motion::MotionSegmentation& s = p.seg;
  const motion::RegionAxis& axis = p.axis;

  io::OutputGroup outputs;  // every output is written before any replaces an older file
  motion::writeMaskPicture(maskPath, s.mask);
  if (args.flowOut) io::writeFloatTiff(*args.flowOut, flow);
  if (args.residualOut) io::writeFloatTiff(*args.residualOut, p.residual);
  if (args.sequence.overlay)
    io::writePicture(*args.sequence.overlay, motion::motionOverlay(frame1, s.mask, axis));
  outputs.commit();

  const auto& a = p.affine.motion.a;
  if (args.sequence.json) {
    io::Json j = io::Json::object();
    j["frame1"] = frame1Path;
    j["frame2"] = frame2Path;
    j["mask"] = maskPath;
    j["width"] = frame1.width();
    j["height"] = frame1.height();
    j["backend"] = toString(backend->kind());
    j["device"] = backend->info().name;
    j["affine"] = affineJson(p.affine);
    io::Json sj = segmentationJson(seg);
    sj["temporal_prior"] = !previous.empty();
    sj["area"] = s.movingPixels;
    sj["energy"] = s.energy;
    j["segmentation"] = std::move(sj);
    io::Json xj = io::Json::object();
    xj["status"] = motion::toString(axis.status);
    xj["area"] = axis.area;
    if (axis.status != motion::AxisStatus::Empty) xj["centroid"] = vec(axis.centroid);
    if (axis.status == motion::AxisStatus::Ok || axis.status == motion::AxisStatus::NoTip) {
      xj["direction"] = vec(axis.direction);
      xj["oriented"] = axis.oriented;
      xj["major_std_px"] = axis.majorStd;
      xj["minor_std_px"] = axis.minorStd;
    }
    if (axis.valid()) xj["tip"] = vec(axis.tip);
    xj["reference"] = seg.direction ? "direction" : "mean residual flow";
    j["axis"] = std::move(xj);
    io::Json tj = io::Json::object();
    tj["flow"] = flowMs;
    tj["affine"] = p.affineMs;
    tj["segmentation"] = p.segMs;
    tj["axis"] = p.axisMs;
    tj["total"] = flowMs + p.affineMs + p.segMs + p.axisMs;
    j["timings_ms"] = std::move(tj);
    std::printf("%s\n", io::dumpJson(j, 2).c_str());
    return 0;
  }
  std::printf(
      "%s -> %s: %dx%d on %s (%s); affine u = %.4g %+.4g x %+.4g y, v = %.4g %+.4g x %+.4g y, "
      "inliers %.1f%%; moving %zu px",
      frame1Path.c_str(), frame2Path.c_str(), frame1.width(), frame1.height(), toString(backend->kind()),
      backend->info().name.c_str(), a[0], a[1], a[2], a[3], a[4], a[5], 100.0 * p.affine.inlierFraction,
      s.movingPixels);
  if (axis.valid()) {
    std::printf("; axis (%.3f, %.3f) tip (%.1f, %.1f)", axis.direction.x(), axis.direction.y(), axis.tip.x(),
                axis.tip.y());
  } else {
    std::printf("; axis %s", motion::toString(axis.status));
  }
  std::printf("; flow %.1f ms, affine %.1f ms, segmentation %.1f ms, axis %.2f ms\n", flowMs, p.affineMs,
              p.segMs, p.axisMs);
  return 0;
}

// A pair in the pipeline: frame -> next, and frame's grey picture for the
// overlay (empty without one).
// One JSON Lines record for a sequence's pair.
io::Json pairRecord(const FlowPair& f, const PairAnalysis& p, const std::vector<Timing>& stageTimes) {
  const motion::RegionAxis& axis = p.axis;
  io::Json j;
  j["record"] = "pair";
  j["frame"] = f.frame;
  j["next"] = f.next;
  j["timestamp_ms"] = f.timestampMs;
  j["detected"] = axis.valid();
  j["status"] = motion::toString(axis.status);
  j["area"] = p.seg.movingPixels;
  j["centroid"] = axis.status != motion::AxisStatus::Empty ? vec(axis.centroid) : io::Json();
  const bool hasAxis = axis.status == motion::AxisStatus::Ok || axis.status == motion::AxisStatus::NoTip;
  j["direction"] = hasAxis ? vec(axis.direction) : io::Json();
  j["angle_deg"] = hasAxis ? io::Json(angleDegrees(axis.direction)) : io::Json();
  j["tip"] = axis.valid() ? vec(axis.tip) : io::Json();
  j["affine"] = {{"a", p.affine.motion.a},
                 {"inlier_fraction", p.affine.inlierFraction},
                 {"converged", p.affine.converged}};
  io::Json ms = timingsJson(stageTimes);
  ms["affine"] = p.affineMs;
  ms["segmentation"] = p.segMs;
  ms["axis"] = p.axisMs;
  j["ms"] = std::move(ms);
  return j;
}

int runMotionSegmentSequence(const MotionSegmentArgs& args) {
  namespace fs = std::filesystem;
  const std::string input = *args.frame1;
  const SequenceOptions& seq = args.sequence;
  const bool images = !seq.noImages;
  const std::optional<std::string> outDir = args.frame2;
  require(!images || outDir, ErrorCode::InvalidArgument, "motion-segment",
          "expected INPUT OUTDIR (strand motion-segment INPUT OUTDIR [options]), or --no-images");
  require(!isSingleImageInput(input), ErrorCode::InvalidArgument, input,
          "motion-segment needs two frames: give FRAME1 FRAME2 OUT_MASK.png, or a folder, glob or video");
  const motion::MotionSegmentationParams seg = segmentationParams(args);
  const FlowParams flowParams = args.flow.params();
  io::GreyOptions grey;
  grey.channel = args.channel;
  // The outputs before the work: a bad path costs nothing.
  if (images) {
    for (const auto& [out, option] :
         {std::pair{&args.flowOut, "--flow-out"}, std::pair{&args.residualOut, "--residual-out"}})
      require(!*out || fs::path(**out).extension() != ".tif", ErrorCode::InvalidArgument, option,
              "for a sequence (" + input + ") the outputs are folders, not .tif files");
    io::ensureOutputFolder(*outDir, "OUTDIR");
    if (args.flowOut) io::ensureOutputFolder(*args.flowOut, "--flow-out");
    if (args.residualOut) io::ensureOutputFolder(*args.residualOut, "--residual-out");
  }
  // The first pair's prior: --previous; every later pair's: the pair before.
  motion::LabelMask previous;
  if (args.previous) previous = motion::readMaskPicture(*args.previous);
  auto source = io::openSource(input, seq.source());
  std::unique_ptr<io::PictureSink> overlay;
  if (seq.overlay)
    overlay = io::openPictureSink(*seq.overlay, seq.overlayFps(source->info()), "motion", "--overlay");
  auto backend = openBackend(args.device);

  const std::optional<int> frames = source->info().frames;
  Progress progress(stderr, Progress::modeForStderr(seq.quiet), "motion-segment",
                    frames ? std::optional<int>(std::max(0, *frames - 1)) : std::nullopt,
                    Progress::steadyClock(), 1.0, "pair");
  int done = 0, detected = 0;
  const auto file = [](const std::string& folder, int index, const char* what, const char* ext) {
    return (fs::path(folder) / io::frameFileName(index, what, ext)).string();
  };
  const auto clock = Progress::steadyClock();
  const double t0 = clock();
  FlowPairOptions pairOptions;
  pairOptions.grey = grey;
  pairOptions.keepGrey = overlay != nullptr;
  pairOptions.command = "motion-segment";
  pairOptions.rangeGiven = seq.frames.has_value();
  pairOptions.onSize = [&](int width, int height) {
    require(previous.empty() || (previous.width() == width && previous.height() == height),
            ErrorCode::InvalidImage, args.previous.value_or("--previous"),
            "previous mask must have the frames' size");
  };
  // The flow of pair t+1 computes while pair t is segmented, in order, so
  // each pair has the mask of the one before.
  const FlowPairStream stream =
      streamFlowPairs(*source, *backend, flowParams, pairOptions, [&](FlowPair& f, FrameResult& r) {
        const Image& flow = r.outputs.at("flow");
        const PairAnalysis p = analysePair(flow, seg, previous);
        if (images) {
          motion::writeMaskPicture(file(*outDir, f.frame, "mask", ".png"), p.seg.mask);
          if (args.flowOut) io::writeFloatTiff(file(*args.flowOut, f.frame, "flow", ".tif"), flow);
          if (args.residualOut)
            io::writeFloatTiff(file(*args.residualOut, f.frame, "residual", ".tif"), p.residual);
        }
        if (overlay) overlay->write(motion::motionOverlay(f.grey, p.seg.mask, p.axis), f.frame);
        previous = p.seg.mask;
        detected += p.axis.valid() ? 1 : 0;
        if (seq.json) std::printf("%s\n", io::dumpJson(pairRecord(f, p, r.stageTimes)).c_str());
        progress.update(++done);
      });
  const int pairs = stream.pairs, width = stream.width, height = stream.height;
  progress.finish(pairs);
  if (overlay) overlay->close();
  const double seconds = clock() - t0;
  if (seq.json) {
    io::Json j;
    j["record"] = "summary";
    j["pairs"] = pairs;
    j["detected"] = detected;
    j["width"] = width;
    j["height"] = height;
    j["input"] = input;
    j["backend"] = toString(backend->kind());
    j["device"] = backend->info().name;
    j["flow"] = eval::stageParamsJson("optical_flow", flowParams);
    io::Json sj = segmentationJson(seg);
    sj["temporal_prior"] =
        args.previous ? "--previous, then the previous pair's mask" : "the previous pair's mask";
    j["segmentation"] = std::move(sj);
    j["fps"] = seconds > 0 ? pairs / seconds : 0.0;
    std::printf("%s\n", io::dumpJson(j).c_str());
  } else {
    std::printf("%s: %d pairs, %dx%d on %s (%s), %.1f pairs/s, needle found in %d of %d pairs%s%s\n",
                input.c_str(), pairs, width, height, toString(backend->kind()), backend->info().name.c_str(),
                seconds > 0 ? pairs / seconds : 0.0, detected, pairs, images ? " -> " : "",
                images ? outDir->c_str() : "");
  }
  return 0;
}

int runMotionSegment(const MotionSegmentArgs& args) {
  // FRAME1 FRAME2 OUT_MASK.png as always; FRAME1 FRAME2 alone keeps its error.
  const bool pair = args.mask || (args.frame2 && io::isImageFile(*args.frame2)) ||
                    (!args.frame2 && !args.sequence.noImages);
  // A sequence's --flow-out and --residual-out may share a folder.
  io::requireDistinctOutputs(
      {{"FRAME1", args.frame1},
       {"FRAME2", args.mask ? args.frame2 : std::nullopt},
       {"--previous", args.previous}},
      {{"OUT_MASK.png", args.mask}, {"--flow-out", args.flowOut}, {"--residual-out", args.residualOut}},
      !pair);
  return pair ? runMotionSegmentPair(args) : runMotionSegmentSequence(args);
}

}  // namespace

Command addMotionSegment(CLI::App& strand) {
  CLI::App* app = strand.add_subcommand(
      "motion-segment",
      "tissue-motion needle localisation (Chen 4.1.3): flow, affine removal, min-cut, axis");
  auto args = std::make_shared<MotionSegmentArgs>();
  addText(*app, "FRAME1", args->frame1,
          "the first frame; or INPUT, a sequence: folder, glob, video, camera:N")
      ->type_name("");
  addText(*app, "FRAME2", args->frame2,
          "the second frame, of the same size; or OUTDIR for a sequence: frame_NNNNNN_mask.png per pair, "
          "named by its first frame")
      ->type_name("");
  addText(*app, "OUT_MASK.png", args->mask, "the moving-pixel mask")->type_name("");
  addBackendOptions(*app, args->device);
  addChannelOption(*app, args->channel);
  addMaxPixelsOption(*app);
  addText(*app, "--direction", args->direction, "the insertion direction (default: undirected)")
      ->type_name("dx,dy");
  addFloat(*app, "--lambda", args->seg.lambda, "weight of the neighbour cost")->type_name("L");
  addFloat(*app, "--k", args->seg.k, "scale of the motion likelihood")->type_name("K");
  addText(*app, "--previous", args->previous,
          "the previous frame's mask, for the temporal prior (a sequence: the first pair's; later pairs "
          "use the pair before)")
      ->type_name("MASK.png");
  addFloat(*app, "--temporal-alpha", args->temporalAlpha,
           "temporal prior: the motion likelihood times A where the previous mask is 1 (pairs: needs "
           "--previous; 1 turns it off)")
      ->type_name("A")
      ->default_str(paramText(args->seg.alpha));
  addText(*app, "--flow-out", args->flowOut,
          "also write the flow as a 2-channel float TIFF; for a sequence a folder of frame_NNNNNN_flow.tif")
      ->type_name("F.tif|DIR");
  addText(*app, "--residual-out", args->residualOut,
          "also write the flow less the affine motion; for a sequence a folder of frame_NNNNNN_residual.tif")
      ->type_name("F.tif|DIR");
  // --alpha is the flow's smoothness; the temporal prior's is --temporal-alpha.
  addFlowOptions(*app, args->flow);
  addSequenceOptions(*app, args->sequence,
                     "the mask outline, axis and tip over the frame: a .avi/.mp4/.mkv video or a folder of "
                     "PNGs; for a pair a .png");
  return {app, [args] { return runMotionSegment(*args); }};
}

}  // namespace strand::cli
