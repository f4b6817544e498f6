// strand demo: the whole system on a generated endoscope clip (or --input):
// segmentation and optical flow on every backend that this machine has,
// each checked against the cpu path by `strand validate`'s comparisons,
// with pictures, overlay videos, per-frame timing series and report.json.
// scripts/demo-report turns report.json into report.html (make demo runs
// both). Parts that cannot run here are reported as skipped, with why.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <opencv2/imgproc.hpp>

#include "strand/cli/commands.hpp"
#include "strand/device.hpp"
#include "strand/error.hpp"
#include "strand/eval/backend_run.hpp"
#include "strand/eval/backend_validation.hpp"
#include "strand/eval/flow_eval_synthetic.hpp"
#include "strand/eval/machine_info.hpp"
#include "strand/eval/stage_params_json.hpp"
#include "strand/eval/synthetic_scene.hpp"
#include "strand/io/checked_file.hpp"
#include "strand/io/convert.hpp"
#include "strand/io/flow_visualize.hpp"
#include "strand/io/frame_source.hpp"
#include "strand/io/image_io.hpp"
#include "strand/io/json.hpp"
#include "strand/io/overlay.hpp"
#include "strand/io/picture_sink.hpp"
#include "strand/stages.hpp"
#include "strand/version.hpp"

namespace strand::cli {
namespace {

namespace fs = std::filesystem;

struct DemoArgs {
  std::optional<std::string> input;
  std::string out = "out/demo";
  std::string size = "640x480";
  int frames = 20, warmup = 1, flowPairs = 3;
  int channel = -1;
  bool noBlur = false, json = false;
  float toleranceScale = 1.0f;
  FrangiOptions frangi;
  BlurOptions blur;
  FlowOptions flow;
};

// The demo's own defaults where the user gave none: the scales of a suture
// thread a few pixels wide, dark on tissue, with the sign-aware blur.
FrangiParams demoFrangi(const FrangiOptions& options) {
  FrangiOptions o = options;
  if (!o.sigma && !o.sigmas) o.sigmas = "1.5,2,3";
  if (!o.bright && !o.dark) o.dark = true;
  return o.params();
}

std::optional<BlurParams> demoBlur(const DemoArgs& args) {
  if (args.noBlur) return std::nullopt;
  if (auto b = args.blur.params()) return b;
  return BlurParams{1.5f, BlurMode::Sign};
}

// The segmentation input: the user's frames, or the generated clip written
// as a video and read back through the same input layer a user's video
// goes through.
struct DemoInput {
  std::vector<Image> frames;
  std::string description;
};

DemoInput loadInput(const DemoArgs& args, const fs::path& outDir) {
  DemoInput in;
  io::SourceOptions so;
  so.range.count = args.warmup + args.frames;
  io::GreyOptions grey;
  grey.channel = args.channel;
  std::string path;
  if (args.input) {
    path = *args.input;
    in.description = *args.input;
  } else {
    const auto [w, h] = parseSize(args.size);
    require(w >= 32 && h >= 32, ErrorCode::InvalidArgument, "--size", "must be at least 32x32");
    const auto clip = eval::makeSutureVideo(w, h, args.warmup + args.frames);
    path = (outDir / "input.avi").string();
    auto sink = io::openPictureSink(path, 30.0, "input", "--out");
    for (std::size_t i = 0; i < clip.size(); ++i) {
      cv::Mat bgr;
      cv::cvtColor(clip[i], bgr, cv::COLOR_GRAY2BGR);
      sink->write(bgr, static_cast<int>(i));
    }
    sink->close();
    io::writePicture((outDir / "input.png").string(), clip.back());
    in.description = "generated suture clip, " + std::to_string(w) + "x" + std::to_string(h) + ", " +
                     std::to_string(clip.size()) + " frames (" + path + ")";
  }
  auto source = io::openSource(path, so);
  while (auto f = source->next()) in.frames.push_back(f->grey(grey));
  require(static_cast<int>(in.frames.size()) > args.warmup, ErrorCode::InvalidArgument, path,
          "has " + std::to_string(in.frames.size()) + " frames; the demo needs more than --warmup " +
              std::to_string(args.warmup));
  return in;
}

// Flow pairs with known motion: the generated texture under a small
// rotation, zoom and shift (one texture per pair), at half the demo size, so
// the flow part stays quick on the cpu drivers. With --input, consecutive
// input frames (scaled to at most 320 px wide), without truth.
struct FlowInput {
  std::vector<eval::FramePair> pairs;
  std::vector<eval::SyntheticFlowPair> truth;  // empty for the user's frames
  std::string description;
};

FlowInput loadFlowInput(const DemoArgs& args, const DemoInput& seg) {
  FlowInput in;
  const int pairs = args.warmup + args.flowPairs;
  if (!args.input) {
    const auto [w, h] = parseSize(args.size);
    const int fw = std::max(32, w / 2), fh = std::max(32, h / 2);
    const double cx = fw / 2.0, cy = fh / 2.0;
    const auto motion = [cx, cy](double x, double y, double* xo, double* yo) {
      const double a = 0.02, s = 1.01;  // 1.15 degrees, 1 % zoom
      const double dx = x - cx, dy = y - cy;
      *xo = cx + s * (std::cos(a) * dx - std::sin(a) * dy) + 1.5;
      *yo = cy + s * (std::sin(a) * dx + std::cos(a) * dy) - 0.75;
    };
    for (int i = 0; i < pairs; ++i) {
      in.truth.push_back(eval::makeWarpedPair(fw, fh, motion, static_cast<std::uint32_t>(i + 1)));
      in.pairs.emplace_back(in.truth.back().frame1, in.truth.back().frame2);
    }
    in.description = "generated texture pairs, " + std::to_string(fw) + "x" + std::to_string(fh) +
                     ", rotation 1.15 deg, zoom 1 %, shift (1.5, -0.75) px, with ground truth";
    return in;
  }
  const double scale = std::min(1.0, 320.0 / seg.frames.front().width());
  const auto shrink = [scale](const Image& im) {
    if (scale >= 1.0) return im;
    cv::Mat small;
    cv::resize(io::toMat(im), small, cv::Size(), scale, scale, cv::INTER_AREA);
    return io::fromMat(small);
  };
  const int available = static_cast<int>(seg.frames.size()) - 1;
  require(available > args.warmup, ErrorCode::InvalidArgument, seg.description,
          "the flow part needs more than --warmup + 1 frames");
  for (int i = 0; i < std::min(pairs, available); ++i)
    in.pairs.emplace_back(shrink(seg.frames[i]), shrink(seg.frames[i + 1]));
  in.description = "consecutive input frames" + std::string(scale < 1.0 ? ", scaled to 320 px wide" : "") +
                   ", no ground truth";
  return in;
}

struct Part {
  std::string name, status, why;
};

int runDemo(const DemoArgs& args) {
  const fs::path outDir = args.out;
  require(args.frames >= 1, ErrorCode::InvalidArgument, "--frames", "must be at least 1");
  require(args.flowPairs >= 1, ErrorCode::InvalidArgument, "--flow-pairs", "must be at least 1");
  require(args.warmup >= 0, ErrorCode::InvalidArgument, "--warmup", "must be >= 0");
  const FrangiParams frangi = demoFrangi(args.frangi);
  const std::optional<BlurParams> blur = demoBlur(args);
  const FlowParams flow = args.flow.params();
  std::error_code ec;
  fs::create_directories(outDir, ec);
  require(!ec, ErrorCode::Io, outDir.string(), "cannot create the output directory: " + ec.message());

  // With --json the report goes to stdout and the running commentary to stderr.
  std::FILE* log = args.json ? stderr : stdout;
  const DemoInput seg = loadInput(args, outDir);
  const FlowInput flowIn = loadFlowInput(args, seg);
  std::fprintf(log, "strand demo: %s\n", seg.description.c_str());

  io::Json report;
  report["strand_version"] = strand::version();
  report["machine"] = {{"cpu", eval::cpuModel()}, {"load_average", eval::loadAverage()}};
  report["input"] = seg.description;
  report["flow_input"] = flowIn.description;
  report["warmup_frames"] = args.warmup;
  report["parameters"] = {{"frangi", eval::segmentationParamsJson(frangi, blur)},
                          {"flow", eval::stageParamsJson("optical_flow", flow)}};
  io::Json backends = io::Json::array(), segRuns = io::Json::array(), flowRuns = io::Json::array(),
           validation = io::Json::array();
  // strand validate's comparisons, on the clip's last frame with the demo's
  // parameters: the cpu reference is computed once, here.
  eval::ValidationParams vp;
  vp.frangi = frangi;
  if (blur) vp.blurSigma = blur->sigma;
  vp.flow = flow;
  vp.toleranceScale = io::jsonFloat(args.toleranceScale);
  const eval::BackendValidator validator(eval::validationInputs(seg.frames.back(), seg.description), vp);
  bool pass = true;
  std::vector<Part> parts;

  for (BackendKind kind : {BackendKind::Cpu, BackendKind::Vulkan, BackendKind::OpenCL}) {
    const std::string name = toString(kind);
    std::string why;
    if (enumerateDevices(kind, &why).empty()) {
      std::fprintf(log, "  %-7s skipped: %s\n", name.c_str(), why.c_str());
      backends.push_back({{"backend", name}, {"status", "skipped"}, {"why", why}});
      validation.push_back({{"backend", name}, {"skipped", true}, {"reason", why}});
      continue;
    }
    DeviceRequest req;
    req.backend = name;
    auto be = createBackend(req);
    backends.push_back({{"backend", name}, {"status", "ran"}, {"device", eval::deviceJson(be->info())}});

    // Segmentation, with the overlay video of every frame.
    const std::string stem = (outDir / name).string();
    auto overlay = io::openPictureSink(stem + "_overlay.avi", 30.0, "overlay", "--out");
    const std::string dirPort = blur ? "blurred_direction" : "direction";
    eval::BackendRun s = eval::runSegmentation(
        *be, seg.frames, frangi, blur, args.warmup,
        [&](std::size_t i, const std::map<std::string, Image>& out) {
          overlay->write(io::ridgeOverlay(seg.frames[i], out.at(dirPort)), static_cast<int>(i));
        });
    overlay->close();
    io::writeFloatTiff(stem + "_vesselness.tif", s.outputs.at("vesselness"));
    io::writeFloatTiff(stem + "_direction.tif", s.outputs.at(dirPort));
    io::writePicture(stem + "_direction.png", io::directionPicture(s.outputs.at(dirPort)));
    io::writePicture(stem + "_overlay.png", io::ridgeOverlay(s.lastFrame, s.outputs.at(dirPort)));
    io::Json sj = s.toJson();
    sj["pictures"] = {{"overlay", name + "_overlay.png"},
                      {"direction", name + "_direction.png"},
                      {"overlay_video", name + "_overlay.avi"}};
    std::fprintf(log, "  %-7s segmentation: %d frames %dx%d, latency median %.2f ms, %.1f fps\n",
                 name.c_str(), s.frames, s.width, s.height, s.medianLatencyMs(), s.framesPerSecond());
    segRuns.push_back(std::move(sj));

    // Optical flow, with its error against the truth per pair.
    std::vector<double> epe;
    eval::BackendRun f = eval::runFlow(
        *be, flowIn.pairs, flow, args.warmup, [&](std::size_t i, const std::map<std::string, Image>& out) {
          if (!flowIn.truth.empty() && static_cast<int>(i) >= args.warmup)
            epe.push_back(eval::meanEndpointError(out.at("flow"), flowIn.truth[i]));
        });
    io::writePicture(stem + "_flow.png", io::flowColourWheel(f.outputs.at("flow")));
    io::Json fj = f.toJson();
    fj["pictures"] = {{"flow", name + "_flow.png"}};
    if (!epe.empty()) {
      fj["series"]["epe_px"] = epe;
      double mean = 0;
      for (double e : epe) mean += e / static_cast<double>(epe.size());
      fj["epe_mean_px"] = io::jsonFloat(mean);
    }
    std::fprintf(log, "  %-7s flow: %d pairs %dx%d, median %.1f ms", name.c_str(), f.frames, f.width,
                 f.height, f.medianStageMs(0));
    if (!epe.empty()) std::fprintf(log, ", mean EPE %.3f px", fj["epe_mean_px"].get<double>());
    std::fprintf(log, "\n");
    flowRuns.push_back(std::move(fj));

    const eval::BackendValidation v = validator.validate(*be);
    pass = pass && v.pass();
    validation.push_back(v.toJson());
    std::fprintf(log, "  %-7s validation against cpu: %s\n", name.c_str(), v.pass() ? "pass" : "FAIL");
  }
  if (!flowIn.truth.empty())
    io::writePicture((outDir / "flow_truth.png").string(), io::flowColourWheel(flowIn.truth.back().truth));

  parts.push_back({"segmentation", "ran", ""});
  parts.push_back({"optical flow", "ran", ""});
  parts.push_back({"validation against the cpu path", "ran", ""});
  parts.push_back(
      {"stereo thread tracker", "skipped", "not built yet (issue 9: the tracker has not landed)"});
  parts.push_back(
      {"ultrasound needle tracker", "skipped", "not built yet (issue 10: the tracker has not landed)"});
  io::Json partsJson = io::Json::array();
  for (const Part& p : parts) partsJson.push_back({{"part", p.name}, {"status", p.status}, {"why", p.why}});
  report["parts"] = std::move(partsJson);
  report["backends"] = std::move(backends);
  report["segmentation"] = std::move(segRuns);
  report["flow"] = std::move(flowRuns);
  report["validation"] = std::move(validation);
  report["pass"] = pass;
  report["flow_truth_picture"] = flowIn.truth.empty() ? io::Json() : io::Json("flow_truth.png");
  io::writeFileChecked((outDir / "report.json").string(), io::dumpJson(report, 2) + "\n");
  std::fprintf(log, "written to %s/ (report.json; make demo also writes report.html)\n",
               outDir.string().c_str());
  if (args.json) std::printf("%s\n", io::dumpJson(report).c_str());
  if (!pass) {
    std::fprintf(stderr,
                 "strand demo: a backend is outside its tolerance against the cpu path (report.json)\n");
    return kExitCheckFailed;
  }
  return 0;
}

}  // namespace

Command addDemo(CLI::App& strand) {
  CLI::App* app = strand.add_subcommand(
      "demo",
      "the whole system on a generated endoscope clip (or --input): segmentation and flow on every "
      "backend, checked against the cpu, with pictures, videos and report.json (defaults: sigmas 1.5,2,3, "
      "dark, c auto, blur 1.5 sign)");
  auto args = std::make_shared<DemoArgs>();
  args->frangi.cAutoByDefault = true;  // as strand frangi: docs/segmentation.md, "A note on c"
  addText(*app, "--input", args->input,
          "frames to run on: an image, folder, glob, video or camera:N (default: a generated suture clip)")
      ->type_name("INPUT");
  addText(*app, "--out", args->out, "the output directory")->type_name("DIR");
  addText(*app, "--size", args->size, "size of the generated clip")->type_name("WxH");
  addInt(*app, "--frames", args->frames, "timed segmentation frames per backend")->type_name("N");
  addInt(*app, "--warmup", args->warmup, "untimed frames first, per part and backend")->type_name("N");
  addInt(*app, "--flow-pairs", args->flowPairs, "timed flow pairs per backend")->type_name("N");
  app->add_flag("--no-blur", args->noBlur, "segment without the directional blur");
  app->add_flag("--json", args->json, "also print report.json on stdout (the commentary goes to stderr)");
  addFloat(*app, "--tolerance-scale", args->toleranceScale,
           "multiplies every validation tolerance (as strand validate; < 1 is stricter)")
      ->type_name("S");
  addChannelOption(*app, args->channel);
  addMaxPixelsOption(*app);
  addFrangiOptions(*app, args->frangi);
  addBlurOptions(*app, args->blur);
  addFlowOptions(*app, args->flow);
  return {app, [args] { return runDemo(*args); }};
}

}  // namespace strand::cli
