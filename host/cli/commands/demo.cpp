// strand demo: thin-structure segmentation on every available backend over a
// generated suture scene (or --input), with pictures, float outputs and a
// report of the timings and of how closely each backend matches the cpu.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <opencv2/imgproc.hpp>

#include "strand/cli/commands.hpp"
#include "strand/device.hpp"
#include "strand/error.hpp"
#include "strand/eval/orientation.hpp"
#include "strand/eval/stage_bench.hpp"
#include "strand/eval/synthetic_scene.hpp"
#include "strand/io/convert.hpp"
#include "strand/io/image_io.hpp"
#include "strand/io/json.hpp"
#include "strand/pipeline.hpp"
#include "strand/stages.hpp"

namespace strand::cli {
namespace {

struct BackendRun {
  std::string backend, device;
  FrameResult result;
  double frangiMs = 0, blurMs = 0, latencyMedian = 0, latencyP90 = 0;
  double maxDvRel = 0, maxDirDeg = 0;
};

struct DemoArgs {
  std::optional<std::string> input;
  std::string out = "out/demo";
  int frames = 10;
};

}  // namespace

static int runDemo(const DemoArgs& args) {
  const std::filesystem::path outDir = args.out;
  const int frames = args.frames;
  require(frames >= 1, ErrorCode::InvalidArgument, "--frames", "must be at least 1");
  std::error_code ec;
  std::filesystem::create_directories(outDir, ec);
  require(!ec, ErrorCode::Io, outDir.string(), "cannot create the output directory: " + ec.message());

  Image grey;
  std::string source;
  if (const auto& in = args.input) {
    grey = io::readGrey(*in);
    source = *in;
  } else {
    const cv::Mat scene = eval::makeSutureScene(640, 480, 1);
    io::writePicture((outDir / "input.png").string(), scene);
    grey = io::toGrey(scene);
    source = "generated suture scene (written to " + (outDir / "input.png").string() + ")";
  }
  FrangiParams fp;
  fp.sigmas = {1.5f, 2.0f, 3.0f};
  fp.polarity = Polarity::Dark;  // suture thread is darker than tissue
  BlurParams bp{1.5f, BlurMode::Sign};
  fp.validate(grey.width(), grey.height());
  bp.validate(grey.width(), grey.height());

  std::printf("strand demo: %dx%d, %s\n", grey.width(), grey.height(), source.c_str());
  std::vector<BackendRun> runs;
  for (BackendKind kind : {BackendKind::Cpu, BackendKind::Vulkan, BackendKind::OpenCL}) {
    std::string why;
    if (enumerateDevices(kind, &why).empty()) {
      std::printf("  %-7s skipped: %s\n", toString(kind), why.c_str());
      continue;
    }
    DeviceRequest req;
    req.backend = toString(kind);
    auto be = createBackend(req);
    PipelineOptions opt;
    opt.framesInFlight = 2;
    opt.warmupFrames = 2;
    opt.readback = {"vesselness", "direction", "blurred_direction"};
    Pipeline p(*be, grey.width(), grey.height(), opt);
    p.add(makeFrangiStage(fp)).add(makeDirectionalBlurStage(bp));
    BackendRun run;
    run.backend = toString(kind);
    run.device = be->info().name;
    std::vector<double> fr, bl;
    const int total = opt.warmupFrames + frames;
    std::uint64_t prev = p.submit(grey);
    for (int i = 1; i <= total; ++i) {
      const std::uint64_t next = i < total ? p.submit(grey) : 0;
      FrameResult r = p.wait(prev);
      if (r.frame >= static_cast<std::uint64_t>(opt.warmupFrames)) {
        fr.push_back(r.stageTimes.at(0).ms);
        bl.push_back(r.stageTimes.at(1).ms);
      }
      run.result = std::move(r);
      prev = next;
    }
    run.frangiMs = eval::medianP90(fr).first;
    run.blurMs = eval::medianP90(bl).first;
    const auto lat = p.latency();
    run.latencyMedian = lat.at(0).medianMs;
    run.latencyP90 = lat.at(0).p90Ms;
    const std::string stem = (outDir / run.backend).string();
    io::writeFloatTiff(stem + "_vesselness.tif", run.result.outputs.at("vesselness"));
    io::writeFloatTiff(stem + "_direction.tif", run.result.outputs.at("blurred_direction"));
    io::writePicture(stem + "_direction.png",
                     io::directionPicture(run.result.outputs.at("blurred_direction")));
    io::writePicture(stem + "_direction_unblurred.png",
                     io::directionPicture(run.result.outputs.at("direction")));
    runs.push_back(std::move(run));
  }

  // Agreement with the cpu reference.
  const Image& refV = runs.at(0).result.outputs.at("vesselness");
  const Image& refD = runs.at(0).result.outputs.at("direction");
  float vmax = 0;
  for (std::size_t i = 0; i < refV.pixelCount(); ++i) vmax = std::max(vmax, refV.data()[i]);
  for (auto& run : runs) {
    const Image& v = run.result.outputs.at("vesselness");
    const Image& d = run.result.outputs.at("direction");
    for (int y = 0; y < v.height(); ++y) {
      for (int x = 0; x < v.width(); ++x) {
        run.maxDvRel =
            std::max(run.maxDvRel, static_cast<double>(std::fabs(v.at(x, y) - refV.at(x, y)) / vmax));
        if (refV.at(x, y) > 0.01f * vmax) {
          run.maxDirDeg = std::max(
              run.maxDirDeg,
              eval::orientationErrorDeg(refD.at(x, y, 0), refD.at(x, y, 1), d.at(x, y, 0), d.at(x, y, 1)));
        }
      }
    }
  }

  io::Json report;
  report["input"] = source;
  report["width"] = grey.width();
  report["height"] = grey.height();
  report["sigmas"] = "1.5,2,3";
  report["polarity"] = "dark";
  report["blur_sigma"] = 1.5;
  report["blur_mode"] = "sign";
  io::Json list = io::Json::array();
  std::string md = "# strand demo report\n\nInput: " + source + ", " + std::to_string(grey.width()) + "x" +
                   std::to_string(grey.height()) +
                   ". Frangi with sigmas 1.5, 2, 3 (dark ridges), sign-aware blur sigma 1.5.\n"
                   "Median of " +
                   std::to_string(frames) +
                   " frames after 2 warm-up frames, 2 frames in flight. Device times per stage; latency is "
                   "submit-to-results wall time.\n\n"
                   "| backend | device | frangi ms | blur ms | latency median ms | latency p90 ms | max dV / "
                   "max V vs cpu | "
                   "max direction diff (deg) |\n|---|---|---|---|---|---|---|---|\n";
  for (const auto& run : runs) {
    list.push_back({{"backend", run.backend},
                    {"device", run.device},
                    {"frangi_ms", run.frangiMs},
                    {"blur_ms", run.blurMs},
                    {"latency_median_ms", run.latencyMedian},
                    {"latency_p90_ms", run.latencyP90},
                    {"max_dv_rel_vs_cpu", run.maxDvRel},
                    {"max_direction_diff_deg", run.maxDirDeg}});
    char row[512];
    std::snprintf(row, sizeof row, "| %s | %s | %.2f | %.2f | %.2f | %.2f | %.2e | %.4f |\n",
                  run.backend.c_str(), run.device.c_str(), run.frangiMs, run.blurMs, run.latencyMedian,
                  run.latencyP90, run.maxDvRel, run.maxDirDeg);
    md += row;
  }
  report["runs"] = std::move(list);
  md +=
      "\nFiles: `<backend>_vesselness.tif` (V), `<backend>_direction.tif` (blurred V'), "
      "`<backend>_direction.png` (hue = orientation, brightness = magnitude).\n";
  std::ofstream((outDir / "report.md").string()) << md;
  std::ofstream((outDir / "report.json").string()) << io::dumpJson(report, 2) << "\n";
  std::printf("\n%s\nwritten to %s/\n", md.c_str(), outDir.string().c_str());
  return 0;
}

Command addDemo(CLI::App& strand) {
  CLI::App* app = strand.add_subcommand("demo", "segmentation on every backend, with pictures and a report");
  auto args = std::make_shared<DemoArgs>();
  addText(*app, "--input", args->input, "the image (default: a generated suture scene)")->type_name("IMAGE");
  addText(*app, "--out", args->out, "the output directory")->type_name("DIR");
  addInt(*app, "--frames", args->frames, "timed frames per backend")->type_name("N");
  return {app, [args] { return runDemo(*args); }};
}

}  // namespace strand::cli
