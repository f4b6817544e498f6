// strand frangi INPUT OUTPUT [options]: one image to TIFFs, or a sequence
// (folder, glob, video, camera:N) through one pipeline to a folder of TIFFs.
#include <cstdio>
#include <filesystem>

#include "strand/cli/commands.hpp"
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
#include "strand/io/overlay.hpp"
#include "strand/io/picture_sink.hpp"
#include "strand/pipeline.hpp"
#include "strand/segmentation.hpp"

namespace strand::cli {
namespace {

// Below this the ridges are far weaker than --c expects: V is ~0 everywhere.
constexpr float kNearZeroV = 1e-3f;

struct FrangiArgs {
  std::optional<std::string> input, output, direction, directionX, directionY, scaleOut;
  DeviceRequest device;
  FrangiOptions frangi;
  BlurOptions blur;
  SequenceOptions sequence;
  int channel = -1;
};

// The parameters that produced a result, for the JSON outputs.
io::Json parametersJson(const FrangiParams& params, const std::optional<BlurParams>& blur,
                        const Backend& backend, const std::string& input) {
  io::Json j;
  j["input"] = input;
  j["backend"] = toString(backend.kind());
  j["device"] = backend.info().name;
  j.update(eval::segmentationParamsJson(params, blur));
  return j;
}

void warnIfNearZero(const ValueStats& v, const FrangiParams& params) {
  if (params.cAuto || v.max >= kNearZeroV) return;
  std::fprintf(stderr,
               "strand: warning: max V is %.3g, nearly zero: the ridges are much weaker than --c %g "
               "expects; try --c auto\n",
               static_cast<double>(v.max), static_cast<double>(params.c));
}

void printStats(const ValueStats& v, const char* note) {
  std::printf("V: min %.4g, max %.4g, p50 %.4g, p99 %.4g%s\n", static_cast<double>(v.min),
              static_cast<double>(v.max), static_cast<double>(v.p50), static_cast<double>(v.p99), note);
}

// One channel of the direction field: OpenCV reads 1-channel float TIFFs
// back (cv::imread IMREAD_UNCHANGED) but not 2-channel ones, and a 3-channel
// one comes back in BGR order, so --direction-x/-y write one file each.
Image component(const Image& field, int c) {
  Image out(field.width(), field.height(), 1);
  for (int y = 0; y < field.height(); ++y)
    for (int x = 0; x < field.width(); ++x) out.at(x, y) = field.at(x, y, c);
  return out;
}

void requireBothComponents(const FrangiArgs& args) {
  require(args.directionX.has_value() == args.directionY.has_value(), ErrorCode::InvalidArgument,
          args.directionX ? "--direction-x" : "--direction-y",
          "give --direction-x and --direction-y together (the two components of V')");
}

void requireTiff(const std::optional<std::string>& out) {
  if (!out) return;
  const auto dot = out->find_last_of('.');
  const auto ext = out->substr(dot == std::string::npos ? out->size() : dot);
  require(ext == ".tif" || ext == ".tiff", ErrorCode::InvalidArgument, *out,
          "outputs must be .tif or .tiff files");
}

int runFrangiImage(const FrangiArgs& args) {
  const std::string input = *args.input;
  const FrangiParams params = args.frangi.params();
  const auto blur = args.blur.params();
  io::GreyOptions grey;
  grey.channel = args.channel;
  // An image is frame 0: a range that skips it is a mistake, not an empty run.
  const io::SourceOptions source = args.sequence.source();
  require(source.range.start == 0, ErrorCode::InvalidArgument, "--start",
          input + " is one image (frame 0); --start " + std::to_string(source.range.start) + " skips it");
  // Check the outputs before the work, so a typo costs nothing.
  requireTiff(args.output);
  requireTiff(args.direction);
  requireTiff(args.directionX);
  requireTiff(args.directionY);
  requireTiff(args.scaleOut);
  std::unique_ptr<io::PictureSink> overlayVideo;
  if (args.sequence.overlay && io::isVideoPath(*args.sequence.overlay))
    overlayVideo =
        io::openPictureSink(*args.sequence.overlay, args.sequence.overlayFps({}), "overlay", "--overlay");
  const Image img = io::readGrey(input, grey);
  params.validate(img.width(), img.height());
  if (blur) blur->validate(img.width(), img.height());
  auto backend = openBackend(args.device);
  const SegmentationResult r = segment(*backend, img, params, blur);
  const Image& direction = blur ? r.blurred : r.direction;
  // Every output is written before any replaces an older file.
  io::OutputGroup outputs;
  if (args.output && !args.sequence.noImages) {
    io::writeFloatTiff(*args.output, r.vesselness);
    if (args.direction) io::writeFloatTiff(*args.direction, direction);
    if (args.directionX) {
      io::writeFloatTiff(*args.directionX, component(direction, 0));
      io::writeFloatTiff(*args.directionY, component(direction, 1));
    }
    if (args.scaleOut) io::writeFloatTiff(*args.scaleOut, r.scale);
  }
  if (args.sequence.overlay) {
    const cv::Mat picture = io::ridgeOverlay(img, direction);
    if (overlayVideo) {
      overlayVideo->write(picture, 0);
      overlayVideo->close();
    } else {
      io::writePicture(*args.sequence.overlay, picture);
    }
  }
  outputs.commit();
  const ValueStats v = valueStats(r.vesselness);
  if (args.sequence.json) {
    io::Json j = parametersJson(params, blur, *backend, input);
    j["width"] = img.width();
    j["height"] = img.height();
    j["v"] = toJson(v);
    j["ms"] = timingsJson(r.timings);
    std::printf("%s\n", io::dumpJson(j).c_str());
  } else {
    std::printf("%s: %dx%d on %s (%s)", input.c_str(), img.width(), img.height(), toString(backend->kind()),
                backend->info().name.c_str());
    for (const auto& t : r.timings) std::printf(", %s %.3f ms", t.label.c_str(), t.ms);
    std::printf("\n");
    printStats(v, "");
  }
  warnIfNearZero(v, params);
  return 0;
}

// One frame in the pipeline: what its results are written with.
struct InFlight {
  int index = 0;
  double timestampMs = 0;
  Image grey;  // for the overlay
};

int runFrangiSequence(const FrangiArgs& args) {
  namespace fs = std::filesystem;
  const std::string input = *args.input;
  const SequenceOptions& seq = args.sequence;
  const FrangiParams params = args.frangi.params();
  const auto blur = args.blur.params();
  io::GreyOptions grey;
  grey.channel = args.channel;
  const bool images = !seq.noImages;
  // The outputs before the work: a bad path costs nothing.
  if (images) {
    for (const auto& out : {args.output, args.direction, args.directionX, args.directionY, args.scaleOut}) {
      if (!out) continue;
      require(fs::path(*out).extension() != ".tif", ErrorCode::InvalidArgument, *out,
              "for a sequence (" + input + ") the outputs are folders, not .tif files");
    }
    io::ensureOutputFolder(*args.output, "OUTPUT");
    if (args.direction) io::ensureOutputFolder(*args.direction, "--direction");
    if (args.directionX) io::ensureOutputFolder(*args.directionX, "--direction-x");
    if (args.directionY) io::ensureOutputFolder(*args.directionY, "--direction-y");
    if (args.scaleOut) io::ensureOutputFolder(*args.scaleOut, "--scale-out");
  }
  auto source = io::openSource(input, seq.source());
  std::unique_ptr<io::PictureSink> overlay;
  if (seq.overlay)
    overlay = io::openPictureSink(*seq.overlay, seq.overlayFps(source->info()), "overlay", "--overlay");
  auto backend = openBackend(args.device);

  const bool wantDirection = overlay || (images && (args.direction || args.directionX));
  PipelineOptions options;
  options.framesInFlight = 2;
  options.warmupFrames = 0;
  options.readback = {"vesselness"};
  if (wantDirection) options.readback.push_back(blur ? "blurred_direction" : "direction");
  if (images && args.scaleOut) options.readback.push_back("scale");
  std::unique_ptr<Pipeline> pipeline;  // sized on the first frame

  Progress progress(stderr, Progress::modeForStderr(seq.quiet), "frangi", source->info().frames,
                    Progress::steadyClock());
  std::vector<ValueStats> stats;
  const auto file = [](const std::string& folder, int index, const char* what) {
    return (fs::path(folder) / io::frameFileName(index, what, ".tif")).string();
  };
  // Two frames in flight: frame t+1 computes while frame t is written.
  FramesInFlight<InFlight> inFlight(options.framesInFlight, [&](InFlight& f, FrameResult& r) {
    const Image& v = r.outputs.at("vesselness");
    if (images) {
      io::writeFloatTiff(file(*args.output, f.index, "vesselness"), v);
      if (args.direction)
        io::writeFloatTiff(file(*args.direction, f.index, "direction"), r.outputs.at(options.readback[1]));
      if (args.directionX) {
        const Image& d = r.outputs.at(options.readback[1]);
        io::writeFloatTiff(file(*args.directionX, f.index, "direction_x"), component(d, 0));
        io::writeFloatTiff(file(*args.directionY, f.index, "direction_y"), component(d, 1));
      }
      if (args.scaleOut) io::writeFloatTiff(file(*args.scaleOut, f.index, "scale"), r.outputs.at("scale"));
    }
    if (overlay) overlay->write(io::ridgeOverlay(f.grey, r.outputs.at(options.readback[1])), f.index);
    stats.push_back(valueStats(v));
    if (seq.json) {
      io::Json j;
      j["record"] = "frame";
      j["frame"] = f.index;
      j["timestamp_ms"] = f.timestampMs;
      j["v"] = toJson(stats.back());
      j["ms"] = timingsJson(r.stageTimes);
      std::printf("%s\n", io::dumpJson(j).c_str());
    }
    progress.update(static_cast<int>(stats.size()));
  });
  const auto start = Progress::steadyClock();
  const double t0 = start();
  int width = 0, height = 0;
  while (auto frame = source->next()) {
    Image g = frame->grey(grey);
    if (!pipeline) {
      width = g.width();
      height = g.height();
      params.validate(width, height);
      if (blur) blur->validate(width, height);
      pipeline = std::make_unique<Pipeline>(*backend, width, height, options);
      pipeline->add(makeFrangiStage(params));
      if (blur) pipeline->add(makeDirectionalBlurStage(*blur));
    }
    // The overlay is drawn over this grey frame once its result is back.
    inFlight.submit(*pipeline, g, {frame->index, frame->timestampMs, overlay ? g : Image()});
  }
  if (pipeline) inFlight.drain(*pipeline);
  require(!stats.empty(), ErrorCode::Io, input, "no frames in " + seq.source().range.describe());
  progress.finish(static_cast<int>(stats.size()));
  if (overlay) overlay->close();
  const double seconds = start() - t0;
  const ValueStats v = sequenceStats(stats);
  const int frames = static_cast<int>(stats.size());
  if (seq.json) {
    io::Json j;
    j["record"] = "summary";
    j["frames"] = frames;
    j["width"] = width;
    j["height"] = height;
    j.update(parametersJson(params, blur, *backend, input));
    j["v"] = toJson(v);
    j["fps"] = seconds > 0 ? frames / seconds : 0.0;
    std::printf("%s\n", io::dumpJson(j).c_str());
  } else {
    std::printf("%s: %d frames, %dx%d on %s (%s), %.1f fps%s%s\n", input.c_str(), frames, width, height,
                toString(backend->kind()), backend->info().name.c_str(), seconds > 0 ? frames / seconds : 0.0,
                images ? " -> " : "", images ? args.output->c_str() : "");
    printStats(v, " (p50, p99: medians over the frames)");
  }
  warnIfNearZero(v, params);
  return 0;
}

int runFrangi(const FrangiArgs& args) {
  require(args.input && (args.output || args.sequence.noImages), ErrorCode::InvalidArgument, "frangi",
          "expected INPUT and OUTPUT (strand frangi INPUT OUTPUT.tif [options])");
  requireBothComponents(args);
  const bool single = isSingleImageInput(*args.input);
  io::requireDistinctOutputs({{"INPUT", args.input}},
                             {{"OUTPUT", args.output},
                              {"--direction", args.direction},
                              {"--direction-x", args.directionX},
                              {"--direction-y", args.directionY},
                              {"--scale-out", args.scaleOut},
                              {"--overlay", args.sequence.overlay}},
                             !single);
  if (single) return runFrangiImage(args);
  return runFrangiSequence(args);
}

}  // namespace

Command addFrangi(CLI::App& strand) {
  CLI::App* app =
      strand.add_subcommand("frangi", "thin-structure segmentation (Frangi vesselness + direction)");
  auto args = std::make_shared<FrangiArgs>();
  addText(*app, "INPUT", args->input,
          "an image (8- or 16-bit, or float TIFF; colour is reduced by --channel), or a sequence: a folder, "
          "a glob, a video or camera:N")
      ->type_name("");
  addText(*app, "OUTPUT.tif", args->output,
          "the vesselness V, a 1-channel float TIFF; for a sequence OUTPUT is a folder (created) of "
          "frame_NNNNNN_vesselness.tif")
      ->type_name("");
  addBackendOptions(*app, args->device);
  args->frangi.cAutoByDefault = true;  // why: docs/segmentation.md, "A note on c"
  addFrangiOptions(*app, args->frangi);
  addBlurOptions(*app, args->blur);
  addChannelOption(*app, args->channel);
  addMaxPixelsOption(*app);
  addText(*app, "--direction", args->direction,
          "write the direction V' (the blurred field with --blur) as a 2-channel float TIFF (libtiff, "
          "tifffile; not cv::imread); for a sequence a folder of frame_NNNNNN_direction.tif")
      ->type_name("FILE.tif|DIR");
  addText(*app, "--direction-x", args->directionX,
          "write the x component of V' as a 1-channel float TIFF that cv::imread reads (needs "
          "--direction-y); for a sequence a folder of frame_NNNNNN_direction_x.tif")
      ->type_name("FILE.tif|DIR");
  addText(*app, "--direction-y", args->directionY,
          "the y component of V' (image rows, down), as --direction-x; for a sequence "
          "frame_NNNNNN_direction_y.tif")
      ->type_name("FILE.tif|DIR");
  addText(*app, "--scale-out", args->scaleOut,
          "write the winning scale per pixel as a float TIFF; for a sequence a folder of "
          "frame_NNNNNN_scale.tif")
      ->type_name("FILE.tif|DIR");
  addSequenceOptions(*app, args->sequence,
                     "V in false colour (hue: direction) over the frame: a .avi/.mp4/.mkv video or a folder "
                     "of PNGs; for an image a .png");
  return {app, [args] { return runFrangi(*args); }};
}

}  // namespace strand::cli
