// strand_flow_bench: the Brox flow stage on every backend next to OpenCV's
// DeepFlow (cv::optflow) and DIS (cv::DISOpticalFlow, medium preset) on the
// MPI-Sintel pairs, at 1024x436 (native) and 640x480 (frames and truth
// resampled). One table of time per frame and EPE over all valid pixels.
//
//   strand_flow_bench --dataset ../shared/data/flow [--sizes 640x480,1024x436]
//       [--methods cpu,vulkan,opencl,deepflow,dis] [--frames N] [--warmup N]
//       [--json OUT.json] [--markdown OUT.md]
//
// Time per frame: wall clock per pair, median of --frames runs after
// --warmup. For the strand backends it is submit-to-results of a one-slot
// video pipeline (frames uploaded, flow read back), and the stage's device
// time is reported beside it; for OpenCV it is calc(). Every method gets the
// same 8-bit-equivalent grey frames (luma of the PNGs).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <opencv2/imgproc.hpp>
#include <opencv2/optflow.hpp>
#include <opencv2/video/tracking.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "strand/cli/app.hpp"
#include "strand/device.hpp"
#include "strand/error.hpp"
#include "strand/eval/flow_eval.hpp"
#include "strand/eval/stage_bench.hpp"
#include "strand/eval/stage_params_json.hpp"
#include "strand/io/convert.hpp"
#include "strand/io/flo_io.hpp"
#include "strand/io/image_io.hpp"
#include "strand/io/json.hpp"
#include "strand/optical_flow.hpp"
#include "strand/pipeline.hpp"

using namespace strand;
using namespace strand::eval;
namespace fs = std::filesystem;

namespace {

struct Pair {
  std::string name;
  Image frame1, frame2, truth;
  std::vector<std::uint8_t> valid;
};

struct Row {
  std::string method, backend, device;
  strand::io::Json params;  // what produced the row
  int width = 0, height = 0;
  double wallMs = 0, deviceMs = -1;   // median over the pairs' medians
  std::map<std::string, double> epe;  // per pair
  std::string note;
};

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  for (std::string item; std::getline(ss, item, ',');) {
    if (!item.empty()) out.push_back(item);
  }
  return out;
}

// Frames to 8-bit grey and back, so every method sees the same quantised
// values (DeepFlow and DIS take CV_8UC1).
cv::Mat to8u(const Image& im) {
  cv::Mat m;
  strand::io::toMat(im).convertTo(m, CV_8U, 255.0);
  return m;
}
Image from8u(const cv::Mat& m) {
  return strand::io::toGrey(m);
}

std::vector<std::uint8_t> readMask(const fs::path& p, int w, int h) {
  std::vector<std::uint8_t> valid(static_cast<std::size_t>(w) * h, 1);
  if (!fs::exists(p)) return valid;
  const Image m = strand::io::readGrey(p.string());
  require(m.width() == w && m.height() == h, ErrorCode::Io, p.string(), "mask size differs from the frames");
  for (std::size_t i = 0; i < valid.size(); ++i) valid[i] = m.data()[i] == 0.0f;
  return valid;
}

// Resamples a pair to w x h: frames with area/linear interpolation, the
// truth with nearest neighbour (no mixing across motion boundaries) scaled
// per axis, the mask with nearest neighbour.
Pair resample(const Pair& p, int w, int h) {
  if (p.frame1.width() == w && p.frame1.height() == h) return p;
  Pair out;
  out.name = p.name;
  const int interp = w < p.frame1.width() ? cv::INTER_AREA : cv::INTER_LINEAR;
  cv::Mat a, b;
  cv::resize(to8u(p.frame1), a, cv::Size(w, h), 0, 0, interp);
  cv::resize(to8u(p.frame2), b, cv::Size(w, h), 0, 0, interp);
  out.frame1 = from8u(a);
  out.frame2 = from8u(b);
  cv::Mat t;
  cv::resize(strand::io::toMat(p.truth), t, cv::Size(w, h), 0, 0, cv::INTER_NEAREST);
  out.truth = strand::io::fromMat(t);
  const float sx = static_cast<float>(w) / static_cast<float>(p.frame1.width());
  const float sy = static_cast<float>(h) / static_cast<float>(p.frame1.height());
  for (std::size_t i = 0; i < out.truth.pixelCount(); ++i) {
    float& u = out.truth.data()[2 * i];
    float& v = out.truth.data()[2 * i + 1];
    if (strand::io::isKnownFlow(u, v)) {
      u *= sx;
      v *= sy;
    }
  }
  cv::Mat m(p.frame1.height(), p.frame1.width(), CV_8U), mr;
  std::copy(p.valid.begin(), p.valid.end(), m.data);
  cv::resize(m, mr, cv::Size(w, h), 0, 0, cv::INTER_NEAREST);
  out.valid.assign(mr.data, mr.data + mr.total());
  return out;
}

std::vector<Pair> loadSintel(const std::string& dir) {
  const fs::path root = fs::path(dir) / "sintel";
  require(fs::is_directory(root), ErrorCode::Io, root.string(),
          "no sintel folder (expected DATASET/sintel/<seq>/)");
  std::vector<fs::path> seqs;
  for (const auto& e : fs::directory_iterator(root)) {
    if (e.is_directory() && fs::exists(e.path() / "gt" / "frame_0002.flo")) seqs.push_back(e.path());
  }
  std::sort(seqs.begin(), seqs.end());
  require(!seqs.empty(), ErrorCode::Io, root.string(), "no Sintel pairs found");
  std::vector<Pair> pairs;
  for (const auto& s : seqs) {
    Pair p;
    p.name = s.filename().string();
    // Quantise once through 8 bits: the PNGs are 8-bit already.
    p.frame1 = from8u(to8u(strand::io::readGrey((s / "frame_0002.png").string())));
    p.frame2 = from8u(to8u(strand::io::readGrey((s / "frame_0003.png").string())));
    p.truth = strand::io::readFlo((s / "gt" / "frame_0002.flo").string());
    p.valid = readMask(s / "gt" / "invalid" / "frame_0002.png", p.frame1.width(), p.frame1.height());
    pairs.push_back(std::move(p));
  }
  return pairs;
}

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

Row runStrand(const std::string& backendName, const std::vector<Pair>& pairs, int w, int h, int frames,
              int warmup) {
  DeviceRequest req;
  req.backend = backendName;
  auto be = createBackend(req);
  Row row;
  row.method = "strand " + backendName;
  row.backend = toString(be->kind());
  row.device = be->info().name;
  row.params = {{"optical_flow", stageParamsJson("optical_flow", FlowParams{})}};
  row.width = w;
  row.height = h;
  PipelineOptions opt;
  opt.inputs = {{"previous", 1}, {"image", 1}};
  opt.framesInFlight = 1;
  opt.warmupFrames = 0;
  opt.readback = {"flow"};
  Pipeline pipe(*be, w, h, opt);
  pipe.add(makeOpticalFlowStage(FlowParams{}));
  std::vector<double> wall, dev;
  for (const Pair& p : pairs) {
    std::vector<double> pw, pd;
    Image flow;
    for (int i = 0; i < warmup + frames; ++i) {
      const auto t0 = std::chrono::steady_clock::now();
      FrameResult r = pipe.wait(pipe.submit({{"previous", p.frame1}, {"image", p.frame2}}));
      const double ms =
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
      if (i >= warmup) {
        pw.push_back(ms);
        pd.push_back(r.stageTimes.empty() ? 0.0 : r.stageTimes[0].ms);
      }
      flow = std::move(r.outputs.at("flow"));
    }
    wall.push_back(median(pw));
    dev.push_back(median(pd));
    row.epe[p.name] = strand::eval::flowErrors(flow, p.truth, p.valid).epe;
    std::fprintf(stderr, "  %s %dx%d %s: %.1f ms, EPE %.3f\n", row.method.c_str(), w, h, p.name.c_str(),
                 wall.back(), row.epe[p.name]);
  }
  row.wallMs = median(wall);
  row.deviceMs = median(dev);
  return row;
}

Row runOpenCv(const std::string& method, const std::vector<Pair>& pairs, int w, int h, int frames,
              int warmup) {
  Row row;
  row.width = w;
  row.height = h;
  row.backend = "opencv";
  row.device = "OpenCV " CV_VERSION ", " + std::to_string(cv::getNumThreads()) + " threads";
  cv::Ptr<cv::DenseOpticalFlow> algo;
  if (method == "deepflow") {
    row.method = "OpenCV DeepFlow";
    row.params = {{"deepflow", "cv::optflow::createOptFlow_DeepFlow() defaults"}};
    algo = cv::optflow::createOptFlow_DeepFlow();
  } else {
    row.method = "OpenCV DIS (medium)";
    row.params = {{"dis", {{"preset", "medium"}}}};
    algo = cv::DISOpticalFlow::create(cv::DISOpticalFlow::PRESET_MEDIUM);
  }
  std::vector<double> wall;
  for (const Pair& p : pairs) {
    const cv::Mat a = to8u(p.frame1), b = to8u(p.frame2);
    std::vector<double> pw;
    cv::Mat flow;
    for (int i = 0; i < warmup + frames; ++i) {
      flow.release();  // DIS reuses a given flow as its initialisation
      const auto t0 = std::chrono::steady_clock::now();
      algo->calc(a, b, flow);
      const double ms =
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
      if (i >= warmup) pw.push_back(ms);
    }
    wall.push_back(median(pw));
    row.epe[p.name] = strand::eval::flowErrors(strand::io::fromMat(flow), p.truth, p.valid).epe;
    std::fprintf(stderr, "  %s %dx%d %s: %.1f ms, EPE %.3f\n", row.method.c_str(), w, h, p.name.c_str(),
                 wall.back(), row.epe[p.name]);
  }
  row.wallMs = median(wall);
  return row;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    namespace cli = strand::cli;
    CLI::App app("The Brox flow stage on every backend next to OpenCV's DeepFlow and DIS on the Sintel pairs",
                 "strand_flow_bench");
    app.formatter(cli::helpFormatter());
    app.option_defaults()->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
    std::string dataset, methodsText = "cpu,vulkan,opencl,deepflow,dis", sizesText = "640x480,1024x436";
    int frames = 3, warmup = 1;
    std::optional<std::string> jsonOut, markdownOut;
    cli::addText(app, "--dataset", dataset, "the flow data (e.g. ../shared/data/flow)")
        ->type_name("DIR")
        ->required();
    cli::addText(app, "--sizes", sizesText, "frame sizes (the pairs are resampled)")->type_name("WxH,...");
    cli::addText(app, "--methods", methodsText, "strand backends and OpenCV methods")->type_name("M,...");
    cli::addInt(app, "--frames", frames, "timed runs per pair")->type_name("N");
    cli::addInt(app, "--warmup", warmup, "untimed runs first")->type_name("N");
    cli::addText(app, "--json", jsonOut, "also write the rows as JSON")->type_name("OUT.json");
    cli::addText(app, "--markdown", markdownOut, "also write the table")->type_name("OUT.md");
    if (const auto code = cli::parseProgram(app, argc, argv)) return *code;

    require(frames >= 1 && warmup >= 0, ErrorCode::InvalidArgument, "strand_flow_bench",
            "bad --frames/--warmup");
    const auto methods = split(methodsText);
    const auto sizes = split(sizesText);
    const std::vector<Pair> native = loadSintel(dataset);

    std::vector<Row> rows;
    for (const auto& size : sizes) {
      const auto [w, h] = strand::cli::parseSize(size);
      std::vector<Pair> pairs;
      for (const auto& p : native) pairs.push_back(resample(p, w, h));
      for (const auto& m : methods) {
        try {
          if (m == "deepflow" || m == "dis") {
            rows.push_back(runOpenCv(m, pairs, w, h, frames, warmup));
          } else {
            rows.push_back(runStrand(m, pairs, w, h, frames, warmup));
          }
        } catch (const Error& e) {
          if (e.code() != ErrorCode::BackendUnavailable) throw;
          Row r;
          r.method = "strand " + m;
          r.width = w;
          r.height = h;
          r.note = std::string("unavailable: ") + e.what();
          rows.push_back(r);
        }
      }
    }

    std::string md = "| method | device | size | ms/frame (wall) | ms/frame (device) |";
    for (const auto& p : native) md += " EPE " + p.name + " |";
    md += "\n|---|---|---|---:|---:|";
    for (std::size_t i = 0; i < native.size(); ++i) md += "---:|";
    md += "\n";
    strand::io::Json jrows = strand::io::Json::array();
    char buf[128];
    for (const Row& r : rows) {
      md += "| " + r.method + " | " + (r.note.empty() ? r.device : r.note) + " | " + std::to_string(r.width) +
            "x" + std::to_string(r.height) + " | ";
      if (!r.note.empty()) {
        md += "| |";
        for (std::size_t i = 0; i < native.size(); ++i) md += " |";
        md += "\n";
        continue;
      }
      std::snprintf(buf, sizeof buf, "%.1f | ", r.wallMs);
      md += buf;
      if (r.deviceMs >= 0) {
        std::snprintf(buf, sizeof buf, "%.1f |", r.deviceMs);
        md += buf;
      } else {
        md += "- |";
      }
      strand::io::Json epe = strand::io::Json::object();
      for (const auto& p : native) {
        std::snprintf(buf, sizeof buf, " %.3f |", r.epe.at(p.name));
        md += buf;
        epe[p.name] = r.epe.at(p.name);
      }
      md += "\n";
      strand::io::Json j = {{"method", r.method}, {"backend", r.backend}, {"device", r.device},
                            {"width", r.width},   {"height", r.height},   {"wall_ms", r.wallMs}};
      if (r.deviceMs >= 0) j["device_ms"] = r.deviceMs;
      j["epe_all"] = std::move(epe);
      j["params"] = r.params;
      jrows.push_back(std::move(j));
    }
    const strand::io::Json out = {{"benchmark", "optical flow, Sintel pairs (EPE over all valid pixels)"},
                                  {"frames", frames},
                                  {"warmup", warmup},
                                  {"rows", std::move(jrows)}};
    std::printf("%s", md.c_str());
    if (const auto& j = jsonOut) {
      std::FILE* f = std::fopen(j->c_str(), "w");
      require(f != nullptr, ErrorCode::Io, *j, "cannot write");
      std::fprintf(f, "%s\n", strand::io::dumpJson(out, 2).c_str());
      std::fclose(f);
    }
    if (const auto& m = markdownOut) {
      std::FILE* f = std::fopen(m->c_str(), "w");
      require(f != nullptr, ErrorCode::Io, *m, "cannot write");
      std::fputs(md.c_str(), f);
      std::fclose(f);
    }
    return 0;
  } catch (const Error& e) {
    std::fprintf(stderr, "strand_flow_bench: error: %s\n", e.what());
    return 2;
  }
}
