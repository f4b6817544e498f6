#include "strand/eval/flow_eval.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>

#include "strand/error.hpp"
#include "strand/io/checked_file.hpp"
#include "strand/io/flo_io.hpp"
#include "strand/io/image_io.hpp"
#include "strand/io/library_messages.hpp"

namespace strand::eval {
namespace fs = std::filesystem;

namespace {
constexpr double kPi = 3.14159265358979323846;
}  // namespace

FlowErrors flowErrors(const Image& flow, const Image& truth, const std::vector<std::uint8_t>& include) {
  require(flow.channels() == 2 && truth.channels() == 2, ErrorCode::InvalidImage, "flow errors",
          "flow and truth must have 2 channels");
  require(flow.width() == truth.width() && flow.height() == truth.height(), ErrorCode::InvalidImage,
          "flow errors",
          "flow is " + std::to_string(flow.width()) + "x" + std::to_string(flow.height()) + ", truth is " +
              std::to_string(truth.width()) + "x" + std::to_string(truth.height()));
  require(include.empty() || include.size() == flow.pixelCount(), ErrorCode::InvalidImage, "flow errors",
          "the mask does not match the flow size");
  FlowErrors e;
  double epe = 0, aae = 0;
  const std::size_t n = flow.pixelCount();
  for (std::size_t i = 0; i < n; ++i) {
    if (!include.empty() && include[i] == 0) continue;
    const double gu = truth.data()[2 * i], gv = truth.data()[2 * i + 1];
    if (!io::isKnownFlow(static_cast<float>(gu), static_cast<float>(gv))) continue;
    const double u = flow.data()[2 * i], v = flow.data()[2 * i + 1];
    epe += std::hypot(u - gu, v - gv);
    const double c =
        (1.0 + u * gu + v * gv) / (std::sqrt(1.0 + u * u + v * v) * std::sqrt(1.0 + gu * gu + gv * gv));
    aae += std::acos(std::clamp(c, -1.0, 1.0)) * 180.0 / kPi;
    ++e.pixels;
  }
  if (e.pixels > 0) {
    e.epe = epe / static_cast<double>(e.pixels);
    e.aae = aae / static_cast<double>(e.pixels);
  }
  return e;
}

namespace {

// 8-bit mask file -> one byte per pixel, 1 where the file is non-zero.
std::vector<std::uint8_t> readMask(const fs::path& path, int w, int h) {
  io::checkImageFile(path.string());  // regular, complete, within the pixel cap
  const cv::Mat m = io::decodeImageFile(path.string(), cv::IMREAD_GRAYSCALE, "mask");
  require(m.cols == w && m.rows == h, ErrorCode::Io, path.string(),
          "mask is " + std::to_string(m.cols) + "x" + std::to_string(m.rows) + ", expected " +
              std::to_string(w) + "x" + std::to_string(h));
  std::vector<std::uint8_t> out(static_cast<std::size_t>(w) * h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) out[static_cast<std::size_t>(y) * w + x] = m.at<std::uint8_t>(y, x) != 0;
  return out;
}

std::vector<std::uint8_t> invert(std::vector<std::uint8_t> m) {
  for (auto& v : m) v = v ? 0 : 1;
  return m;
}

std::vector<std::uint8_t> both(const std::vector<std::uint8_t>& a, const std::vector<std::uint8_t>& b) {
  std::vector<std::uint8_t> out(a.size());
  for (std::size_t i = 0; i < a.size(); ++i) out[i] = a[i] && b[i];
  return out;
}

FlowEvalPair runPair(Backend& backend, const FlowParams& params, const std::string& name, const fs::path& f1,
                     const fs::path& f2, const fs::path& gt, Image* flowOut, Image* truthOut) {
  const Image a = io::readGrey(f1.string()), b = io::readGrey(f2.string());
  const Image truth = io::readFlo(gt.string());
  require(truth.width() == a.width() && truth.height() == a.height(), ErrorCode::Io, gt.string(),
          "ground truth size differs from the frames");
  const auto t0 = std::chrono::steady_clock::now();
  Image flow = estimateFlow(backend, a, b, params);
  FlowEvalPair p;
  p.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  p.name = name;
  p.width = a.width();
  p.height = a.height();
  *flowOut = std::move(flow);
  *truthOut = truth;
  return p;
}

// A region with no valid ground-truth pixel would print EPE 0 over 0
// pixels: a perfect score for work that was not measured.
void requireMeasuredRegions(const FlowEvalPair& p, const fs::path& gt) {
  for (const auto& [region, e] : p.regions)
    require(e.pixels > 0, ErrorCode::InvalidImage, gt.string(),
            "the ground truth has no valid pixel in region '" + region + "' of " + p.name +
                " (every vector unknown, or masked out): nothing to measure");
}

}  // namespace

FlowEvalReport evaluateFlowDataset(Backend& backend, const std::string& dir, const FlowParams& params) {
  require(fs::is_directory(dir), ErrorCode::Io, dir, "dataset folder does not exist");
  FlowEvalReport r;
  r.backend = toString(backend.kind());
  r.device = backend.info().name;
  r.params = params;
  Image flow, truth;
  const fs::path yos = fs::path(dir) / "yosemite";
  if (fs::exists(yos / "yos9.tif") && fs::exists(yos / "yos10.tif") && fs::exists(yos / "yos9_gt.flo")) {
    FlowEvalPair p = runPair(backend, params, "yosemite yos9->yos10", yos / "yos9.tif", yos / "yos10.tif",
                             yos / "yos9_gt.flo", &flow, &truth);
    p.regions.emplace_back("with sky", flowErrors(flow, truth));
    if (fs::exists(yos / "sky_mask.png")) {
      const auto sky = readMask(yos / "sky_mask.png", p.width, p.height);
      p.regions.emplace_back("without sky", flowErrors(flow, truth, invert(sky)));
    }
    requireMeasuredRegions(p, yos / "yos9_gt.flo");
    r.pairs.push_back(std::move(p));
    // The same truth against the previous pair: the Barron et al. flow at
    // yos9 matches yos8 -> yos9 more closely (docs/optical-flow.md), so both
    // are reported; the required row is the one above.
    if (fs::exists(yos / "yos8.tif")) {
      FlowEvalPair q = runPair(backend, params, "yosemite yos8->yos9 (same truth)", yos / "yos8.tif",
                               yos / "yos9.tif", yos / "yos9_gt.flo", &flow, &truth);
      q.regions.emplace_back("with sky", flowErrors(flow, truth));
      if (fs::exists(yos / "sky_mask.png")) {
        const auto sky = readMask(yos / "sky_mask.png", q.width, q.height);
        q.regions.emplace_back("without sky", flowErrors(flow, truth, invert(sky)));
      }
      requireMeasuredRegions(q, yos / "yos9_gt.flo");
      r.pairs.push_back(std::move(q));
    }
  } else {
    r.skipped.push_back(yos.string());
  }
  const fs::path sintel = fs::path(dir) / "sintel";
  std::vector<fs::path> seqs;
  if (fs::is_directory(sintel)) {
    for (const auto& e : fs::directory_iterator(sintel)) {
      if (e.is_directory() && fs::exists(e.path() / "gt" / "frame_0002.flo")) seqs.push_back(e.path());
    }
  }
  std::sort(seqs.begin(), seqs.end());
  if (seqs.empty()) r.skipped.push_back(sintel.string());
  for (const fs::path& s : seqs) {
    FlowEvalPair p = runPair(backend, params, "sintel " + s.filename().string(), s / "frame_0002.png",
                             s / "frame_0003.png", s / "gt" / "frame_0002.flo", &flow, &truth);
    std::vector<std::uint8_t> valid(flow.pixelCount(), 1);
    if (fs::exists(s / "gt" / "invalid" / "frame_0002.png")) {
      valid = invert(readMask(s / "gt" / "invalid" / "frame_0002.png", p.width, p.height));
    }
    p.regions.emplace_back("all", flowErrors(flow, truth, valid));
    if (fs::exists(s / "gt" / "occlusions" / "frame_0002.png")) {
      const auto occ = readMask(s / "gt" / "occlusions" / "frame_0002.png", p.width, p.height);
      p.regions.emplace_back("noc", flowErrors(flow, truth, both(valid, invert(occ))));
    }
    requireMeasuredRegions(p, s / "gt" / "frame_0002.flo");
    r.pairs.push_back(std::move(p));
  }
  require(!r.pairs.empty(), ErrorCode::Io, dir,
          "no evaluation pairs found (expected yosemite/yos9.tif, yos10.tif, yos9_gt.flo and/or "
          "sintel/<seq>/frame_0002.png, frame_0003.png, gt/frame_0002.flo)");
  return r;
}

std::string flowEvalTable(const FlowEvalReport& r) {
  std::string out =
      "| pair | size | region | EPE (px) | AAE (deg) | pixels | time (s) |\n"
      "|---|---|---|---:|---:|---:|---:|\n";
  char buf[256];
  double sumEpe = 0, sumAae = 0;
  int count = 0;
  for (const auto& p : r.pairs) {
    for (const auto& [region, e] : p.regions) {
      std::snprintf(buf, sizeof buf, "| %s | %dx%d | %s | %.3f | %.2f | %ld | %.2f |\n", p.name.c_str(),
                    p.width, p.height, region.c_str(), e.epe, e.aae, e.pixels, p.seconds);
      out += buf;
    }
    sumEpe += p.regions.front().second.epe;
    sumAae += p.regions.front().second.aae;
    ++count;
  }
  std::snprintf(buf, sizeof buf, "| overall (mean of the pairs' first row) | | | %.3f | %.2f | | |\n",
                sumEpe / count, sumAae / count);
  out += buf;
  for (const auto& s : r.skipped) out += "\n(skipped: " + s + " not found)";
  return out + "\n";
}

io::Json flowEvalJson(const FlowEvalReport& r) {
  const io::Json params = {{"alpha", io::jsonFloat(r.params.alpha)},
                           {"gamma", io::jsonFloat(r.params.gamma)},
                           {"epsilon", io::jsonFloat(r.params.epsilon)},
                           {"eta", io::jsonFloat(r.params.eta)},
                           {"presmooth", io::jsonFloat(r.params.presmooth)},
                           {"min_level_size", r.params.minLevelSize},
                           {"levels", r.params.levels},
                           {"outer", r.params.outerIterations},
                           {"inner", r.params.innerIterations},
                           {"sor", r.params.sorIterations},
                           {"omega", io::jsonFloat(r.params.omega)},
                           {"border", r.params.border == FlowBorder::Mirror ? "mirror" : "clamp"}};
  io::Json pairs = io::Json::array();
  double sumEpe = 0, sumAae = 0;
  for (const auto& p : r.pairs) {
    io::Json regions = io::Json::object();
    for (const auto& [region, e] : p.regions)
      regions[region] = {{"epe", e.epe}, {"aae_deg", e.aae}, {"pixels", e.pixels}};
    pairs.push_back({{"pair", p.name},
                     {"width", p.width},
                     {"height", p.height},
                     {"seconds", p.seconds},
                     {"errors", std::move(regions)}});
    sumEpe += p.regions.front().second.epe;
    sumAae += p.regions.front().second.aae;
  }
  const double n = static_cast<double>(r.pairs.size());
  return {{"backend", r.backend},
          {"device", r.device},
          {"params", params},
          {"pairs", std::move(pairs)},
          {"overall", {{"mean_epe", sumEpe / n}, {"mean_aae_deg", sumAae / n}}},
          {"skipped", r.skipped}};
}

}  // namespace strand::eval
