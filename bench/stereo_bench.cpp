// strand_stereo_bench: the stereo device stages on every backend, with their
// OpenCV (and strand_host double-precision) counterparts in the same run.
//   remap      at each --sizes (a rectification map, bilinear, constant border)
//              vs cv::remap (CV_32FC1 image, CV_32FC2 map, INTER_LINEAR)
//   reproject  at each --sizes vs cv::reprojectImageTo3D
//   project    --points curve samples (an N x 1 frame; both views, pixel,
//              Jacobian and projected t, n, b) vs cv::projectPoints (both
//              views, pixels only) and the host reference projectStereo
//   deproject  --points samples (Eq. 3.16, both views) vs the host reference
// Device stages report their stage timers (device time), frames one at a
// time; the CPU baselines report wall time. Writes DIR/stereo_bench.json and
// DIR/stereo_bench.md and prints the table.
//
//   strand_stereo_bench [--out DIR] [--sizes 640x480,1920x1080]
//                       [--points 4096,65536] [--frames N]
//                       [--backends cpu,vulkan,opencl]
#include <Eigen/Core>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/core/eigen.hpp>
#include <opencv2/core/version.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "strand/cli/app.hpp"
#include "strand/device.hpp"
#include "strand/error.hpp"
#include "strand/eval/bench_inputs.hpp"
#include "strand/eval/machine_info.hpp"
#include "strand/eval/stage_bench.hpp"
#include "strand/eval/stage_params_json.hpp"
#include "strand/eval/synthetic_scene.hpp"
#include "strand/geometry/stereo_rectify.hpp"
#include "strand/io/convert.hpp"
#include "strand/io/json.hpp"
#include "strand/stage_registry.hpp"

namespace fs = std::filesystem;
using strand::eval::StageBenchConfig;
using strand::eval::StageBenchResult;
using strand::io::Json;

namespace {

struct Row {
  StageBenchResult r;
  long items = 0;       // pixels or curve samples per frame
  std::string unit;     // "Mpix/s" or "Mpoints/s"
  std::string error;    // non-empty: the measurement failed
  std::string command;  // how to reproduce a device row
};

std::vector<std::string> splitComma(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ',')) {
    if (!item.empty()) out.push_back(item);
  }
  return out;
}

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

// Frames per measurement: enough for a stable median, few enough that the
// default run stays within a few minutes on 2 cores (lavapipe and PoCL are
// CPU drivers there).
int framesFor(const strand::DeviceInfo* info, long items, int override) {
  if (override > 0) return override;
  const bool big = items > 1'000'000;
  if (!info || info->backend == strand::BackendKind::Cpu || info->type == strand::DeviceType::Cpu) {
    return big ? 8 : 20;
  }
  return big ? 30 : 50;
}

// Median and p90 wall time of fn over frames runs after 2 warm-up runs.
std::pair<double, double> timeWall(int frames, const std::function<void()>& fn) {
  std::vector<double> ms;
  for (int i = 0; i < frames + 2; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    fn();
    const double t = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    if (i >= 2) ms.push_back(t);
  }
  return strand::eval::medianP90(ms);
}

// A baseline computes what the stage of its name computes on the bench
// inputs: the same parameters (remap: the stage's defaults, constant border 0
// as cv::remap's; the others the bench rig's cameras or Q).
strand::io::Json baselineParams(const std::string& stage) {
  strand::eval::SyntheticBenchInputs inputs;
  std::any params;
  if (stage == "project" || stage == "deproject") params = inputs.projection();
  if (stage == "reproject") params = inputs.reprojection();
  return {{stage, strand::eval::stageParamsJson(stage, params)}};
}

Row baselineRow(const std::string& stage, const std::string& backend, const std::string& device, int w, int h,
                int frames, std::pair<double, double> t, const std::string& unit) {
  Row row;
  row.r.stage = stage;
  row.r.backend = backend;
  row.r.device = device;
  row.r.timing = "wall";
  row.r.width = w;
  row.r.height = h;
  row.r.frames = frames;
  row.r.params = baselineParams(stage);
  std::tie(row.r.medianMs, row.r.p90Ms) = t;
  row.items = static_cast<long>(w) * h;
  row.r.mpixPerS = row.items / (row.r.medianMs * 1000.0);
  row.unit = unit;
  return row;
}

class StereoBench {
 public:
  StereoBench(fs::path out, std::vector<std::pair<int, int>> sizes, std::vector<int> points, int frames,
              std::vector<std::string> backends)
      : out_(std::move(out)),
        sizes_(std::move(sizes)),
        points_(std::move(points)),
        frames_(frames),
        backends_(std::move(backends)) {}

  int run() {
    openBackends();
    // The registry's stereo benchmarks: image stages at every --sizes, sample
    // stages at every --points; each with its OpenCV / host baseline, if any.
    const auto stages = strand::benchRegistry("stereo");
    for (auto [w, h] : sizes_) {
      for (const strand::BenchEntry* s : stages) {
        if (s->unit != "Mpix/s") continue;
        for (auto& b : open_) device(*b, s->name, w, h, s->unit);
        if (s->name == "remap") baselineRemap(w, h);
        if (s->name == "reproject") baselineReproject(w, h);
      }
    }
    for (int n : points_) {
      for (const strand::BenchEntry* s : stages) {
        if (s->unit == "Mpix/s") continue;
        for (auto& b : open_) device(*b, s->name, n, 1, s->unit);
        if (s->name == "project") baselineProject(n);
        if (s->name == "deproject") baselineDeproject(n);
      }
    }
    write();
    return failed_ ? 1 : 0;
  }

 private:
  void openBackends() {
    const std::vector<std::string> names =
        backends_.empty() ? std::vector<std::string>{"cpu", "vulkan", "opencl"} : backends_;
    for (const std::string& name : names) {
      std::string why;
      if (strand::enumerateDevices(strand::parseBackendKind(name), &why).empty()) {
        notes_.push_back(name + ": not available (" + (why.empty() ? "no device" : why) + ")");
        if (!backends_.empty()) failed_ = true;
        continue;
      }
      strand::DeviceRequest req;
      req.backend = name;
      open_.push_back(strand::createBackend(req));
    }
  }

  void device(strand::Backend& backend, const std::string& stage, int w, int h, const std::string& unit) {
    const long items = static_cast<long>(w) * h;
    StageBenchConfig cfg;
    cfg.stage = stage;
    cfg.width = w;
    cfg.height = h;
    cfg.frames = framesFor(&backend.info(), items, frames_);
    cfg.warmup = 3;
    std::fprintf(stderr, "%s %dx%d on %s (%d frames) ... ", stage.c_str(), w, h,
                 strand::toString(backend.kind()), cfg.frames);
    Row row;
    row.items = items;
    row.unit = unit;
    row.command = "strand bench " + stage + " --backend " + strand::toString(backend.kind()) + " --size " +
                  std::to_string(w) + "x" + std::to_string(h) + " --frames " + std::to_string(cfg.frames) +
                  " --json";
    try {
      row.r = strand::eval::benchStage(backend, cfg);
    } catch (const std::exception& e) {
      row.error = e.what();
      row.r.stage = stage;
      row.r.backend = strand::toString(backend.kind());
      row.r.device = backend.info().name;
      row.r.width = w;
      row.r.height = h;
      row.r.medianMs = row.r.p90Ms = row.r.mpixPerS = std::nan("");
      failed_ = true;
    }
    report(row);
  }

  void report(Row row) {
    if (row.error.empty()) {
      std::fprintf(stderr, "median %.3f ms, %.2f %s\n", row.r.medianMs, row.r.mpixPerS, row.unit.c_str());
    } else {
      std::fprintf(stderr, "FAILED: %s\n", row.error.c_str());
    }
    rows_.push_back(std::move(row));
  }

  std::string cvDevice(const std::string& what) const {
    return std::string("OpenCV ") + CV_VERSION + " " + what + ", cv threads " +
           std::to_string(cv::getNumThreads());
  }

  void baselineRemap(int w, int h) {
    const int frames = framesFor(nullptr, static_cast<long>(w) * h, frames_);
    std::fprintf(stderr, "remap %dx%d cv::remap (%d frames) ... ", w, h, frames);
    const cv::Mat src = strand::io::toMat(strand::io::toGrey(strand::eval::makeSutureScene(w, h, 11)));
    const strand::Image map = strand::eval::benchRemapMap(w, h);
    const cv::Mat m(h, w, CV_32FC2, const_cast<float*>(map.data()));
    cv::Mat dst;
    const auto t = timeWall(frames, [&] { cv::remap(src, dst, m, cv::noArray(), cv::INTER_LINEAR); });
    report(baselineRow("remap", "opencv", cvDevice("cv::remap INTER_LINEAR"), w, h, frames, t, "Mpix/s"));
  }

  void baselineReproject(int w, int h) {
    const int frames = framesFor(nullptr, static_cast<long>(w) * h, frames_);
    std::fprintf(stderr, "reproject %dx%d cv::reprojectImageTo3D (%d frames) ... ", w, h, frames);
    const strand::Image d = strand::eval::benchDisparity(w, h);
    const cv::Mat dm(h, w, CV_32F, const_cast<float*>(d.data()));
    cv::Mat Q, xyz;
    cv::eigen2cv(strand::eval::benchRig(640, 480).Q, Q);
    const auto t = timeWall(frames, [&] { cv::reprojectImageTo3D(dm, xyz, Q, false, CV_32F); });
    report(baselineRow("reproject", "opencv", cvDevice("cv::reprojectImageTo3D"), w, h, frames, t, "Mpix/s"));
  }

  void baselineProject(int n) {
    const int frames = framesFor(nullptr, n, frames_);
    const auto samples = strand::eval::benchFrames(n);
    const strand::geometry::StereoRig rig = strand::eval::benchRig(640, 480);
    std::fprintf(stderr, "project %d cv::projectPoints (%d frames) ... ", n, frames);
    std::vector<cv::Point3f> pts;
    for (const auto& f : samples) {
      pts.emplace_back(static_cast<float>(f.point.x()), static_cast<float>(f.point.y()),
                       static_cast<float>(f.point.z()));
    }
    const strand::geometry::CvCamera c1 = strand::geometry::toCv(rig.left),
                                     c2 = strand::geometry::toCv(rig.right);
    const cv::Mat &K1 = c1.K, &D1 = c1.D, &K2 = c2.K, &D2 = c2.D;
    cv::Mat R, rvec, tvec;
    cv::eigen2cv(rig.rightFromLeft.R, R);
    cv::Rodrigues(R, rvec);
    cv::eigen2cv(rig.rightFromLeft.t, tvec);
    const cv::Mat zero = cv::Mat::zeros(3, 1, CV_64F);
    std::vector<cv::Point2f> left, right;
    auto t = timeWall(frames, [&] {
      cv::projectPoints(pts, zero, zero, K1, D1, left);
      cv::projectPoints(pts, rvec, tvec, K2, D2, right);
    });
    report(baselineRow("project", "opencv", cvDevice("cv::projectPoints x2 (pixels only)"), n, 1, frames, t,
                       "Mpoints/s"));
    std::fprintf(stderr, "project %d host reference (%d frames) ... ", n, frames);
    t = timeWall(frames, [&] { (void)strand::geometry::projectStereo(rig, samples); });
    report(baselineRow("project", "host-double",
                       "strand_host projectStereo (double, 1 thread; pixel, J, J t, J n, J b)", n, 1, frames,
                       t, "Mpoints/s"));
  }

  void baselineDeproject(int n) {
    const int frames = framesFor(nullptr, n, frames_);
    const auto samples = strand::eval::benchFrames(n);
    const strand::geometry::StereoRig rig = strand::eval::benchRig(640, 480);
    const auto proj = strand::geometry::projectStereo(rig, samples);
    std::fprintf(stderr, "deproject %d host reference (%d frames) ... ", n, frames);
    const auto t = timeWall(frames, [&] {
      for (std::size_t i = 0; i < samples.size(); ++i) {
        (void)strand::geometry::deproject(proj[i], samples[i], {0.5, 0.5}, {-0.25, -0.25});
      }
    });
    report(baselineRow("deproject", "host-double", "strand_host deproject (double, 1 thread, SVD per sample)",
                       n, 1, frames, t, "Mpoints/s"));
  }

  std::string table() const {
    std::string md =
        "| stage | size / samples | backend | device | timing | median ms | p90 ms | throughput |\n"
        "|---|---|---|---|---|---:|---:|---:|\n";
    for (const Row& row : rows_) {
      const std::string size = row.r.height == 1 && row.unit == "Mpoints/s"
                                   ? std::to_string(row.r.width) + " samples"
                                   : std::to_string(row.r.width) + "x" + std::to_string(row.r.height);
      md += "| " + row.r.stage + " | " + size + " | " + row.r.backend + " | " + row.r.device + " | " +
            row.r.timing + " | ";
      if (!row.error.empty()) {
        md += "failed: " + row.error + " | | |\n";
        continue;
      }
      md += fmt("%.3f", row.r.medianMs) + " | " + fmt("%.3f", row.r.p90Ms) + " | " +
            fmt("%.2f", row.r.mpixPerS) + " " + row.unit + " |\n";
    }
    return md;
  }

  void write() const {
    fs::create_directories(out_);
    Json results = Json::array();
    for (const Row& row : rows_) {
      Json j = row.r.toJson();
      j["items"] = row.items;
      j["unit"] = row.unit;
      if (!row.error.empty()) j["error"] = row.error;
      if (!row.command.empty()) j["command"] = row.command;
      results.push_back(std::move(j));
    }
    const Json doc = {{"cpu", strand::eval::cpuModel()},
                      {"hardware_threads", std::thread::hardware_concurrency()},
                      {"load_average_before", loadBefore_},
                      {"load_average_after", strand::eval::loadAverage()},
                      {"opencv", CV_VERSION},
                      {"notes", notes_},
                      {"results", std::move(results)}};
    std::ofstream(out_ / "stereo_bench.json") << strand::io::dumpJson(doc, 2) << "\n";
    std::string md = "# Stereo device stages benchmark\n\n";
    md += "CPU: " + strand::eval::cpuModel() + " (" + std::to_string(std::thread::hardware_concurrency()) +
          " threads); load average " + loadBefore_ + " before, " + strand::eval::loadAverage() +
          " after.\n\n";
    md +=
        "Device rows: stage timers, one frame at a time (reproduce one with its `strand bench` command in "
        "stereo_bench.json). Baseline rows: wall time. For project/deproject the frame is N x 1 curve "
        "samples "
        "and throughput is millions of samples per second.\n\n";
    md += table();
    for (const auto& n : notes_) md += "\n- " + n;
    std::ofstream(out_ / "stereo_bench.md") << md << "\n";
    std::printf("%s", table().c_str());
    std::fprintf(stderr, "wrote %s and %s\n", (out_ / "stereo_bench.json").c_str(),
                 (out_ / "stereo_bench.md").c_str());
  }

  fs::path out_;
  std::vector<std::pair<int, int>> sizes_;
  std::vector<int> points_;
  int frames_;
  std::vector<std::string> backends_;
  std::vector<std::unique_ptr<strand::Backend>> open_;
  std::vector<Row> rows_;
  std::vector<std::string> notes_;
  std::string loadBefore_ = strand::eval::loadAverage();
  bool failed_ = false;
};

}  // namespace

int main(int argc, char** argv) {
  try {
    namespace cli = strand::cli;
    CLI::App app(
        "The stereo device stages (remap, reproject, project, deproject) on every backend next to "
        "OpenCV; writes DIR/stereo_bench.json and DIR/stereo_bench.md",
        "strand_stereo_bench");
    app.formatter(cli::helpFormatter());
    app.option_defaults()->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
    std::string out = "stereo-bench", sizesText = "640x480,1920x1080", pointsText = "4096,65536",
                backendsText;
    int frames = 0;
    cli::addText(app, "--out", out, "output directory")->type_name("DIR");
    cli::addText(app, "--sizes", sizesText, "image sizes of remap and reproject")->type_name("WxH,...");
    cli::addText(app, "--points", pointsText, "curve samples of project and deproject")->type_name("N,...");
    cli::addInt(app, "--frames", frames, "timed frames per run (0: per backend)")->type_name("N");
    cli::addText(app, "--backends", backendsText, "the backends to run (default: all available)")
        ->type_name("cpu,vulkan,opencl");
    if (const auto code = cli::parseProgram(app, argc, argv)) return *code;

    std::vector<std::pair<int, int>> sizes;
    for (const auto& s : splitComma(sizesText)) {
      sizes.push_back(cli::parseSize(s));
    }
    std::vector<int> points;
    for (const auto& s : splitComma(pointsText)) {
      points.push_back(cli::parseInt(s, "--points"));
      strand::require(points.back() > 0, strand::ErrorCode::InvalidArgument, "--points", "must be positive");
    }
    StereoBench bench(out, sizes, points, frames, splitComma(backendsText));
    return bench.run();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "strand_stereo_bench: %s\n", e.what());
    return 2;
  }
}
