// strand calibrate-stereo: a two-camera rig from image pairs of a pattern,
// written as OpenCV FileStorage YAML (geometry/rig_io.hpp).
#include <algorithm>
#include <cstdio>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <tuple>

#include "strand/cli/commands.hpp"
#include "strand/error.hpp"
#include "strand/geometry/calibration_plausibility.hpp"
#include "strand/geometry/rig_io.hpp"
#include "strand/geometry/stereo_calibration.hpp"
#include "strand/io/distinct_paths.hpp"
#include "strand/io/json.hpp"

namespace strand::cli {
namespace {

std::vector<std::string> expand(const std::string& pattern, const std::string& option) {
  std::vector<cv::String> found;
  try {
    cv::glob(pattern, found, false);
  } catch (const cv::Exception& e) {
    throw Error(ErrorCode::InvalidArgument, option, "no files match '" + pattern + "' (" + e.err + ")");
  }
  require(!found.empty(), ErrorCode::InvalidArgument, option, "no files match '" + pattern + "'");
  std::vector<std::string> out(found.begin(), found.end());
  std::sort(out.begin(), out.end());
  return out;
}

struct CalibrateStereoArgs {
  std::string left, right, board, out, pattern = "chessboard";
  float square = 0;
  int minViews = geometry::StereoCalibrationOptions{}.minViews;
  float maxViewError = 0, alpha = 0;
  bool fixK3 = false, zeroTangent = false, json = false;
};

void printReport(const geometry::StereoCalibrationResult& res, const geometry::PatternSpec& pattern,
                 std::size_t pairs) {
  std::printf("calibrate-stereo: %zu image pairs, %d used, %zu rejected (%s %dx%d, %g mm)\n", pairs,
              res.usedViews, pairs - static_cast<std::size_t>(res.usedViews),
              geometry::toString(pattern.kind), pattern.grid.width, pattern.grid.height, pattern.spacing);
  for (const auto& v : res.views) {
    if (!v.used) std::printf("  rejected: %s + %s: %s\n", v.left.c_str(), v.right.c_str(), v.reason.c_str());
  }
  std::printf("  %-5s %9s %9s  images\n", "view", "left px", "right px");
  int k = 0;
  for (const auto& v : res.views) {
    if (v.used)
      std::printf("  %-5d %9.4f %9.4f  %s + %s\n", k++, v.rmsLeft, v.rmsRight, v.left.c_str(),
                  v.right.c_str());
  }
  std::printf("overall RMS reprojection error: %.4f px\n", res.rms);
  for (const auto& [name, c, sd] : {std::tuple{"left: ", &res.rig.left, &res.stdLeft},
                                    std::tuple{"right:", &res.rig.right, &res.stdRight}}) {
    std::printf(
        "%s fx %.3f (+- %.3f) fy %.3f (+- %.3f) cx %.3f (+- %.3f) cy %.3f (+- %.3f); k1 %.5f k2 %.5f p1 %.6f "
        "p2 %.6f k3 %.5f\n",
        name, c->K(0, 0), (*sd)[0], c->K(1, 1), (*sd)[1], c->K(0, 2), (*sd)[2], c->K(1, 2), (*sd)[3],
        c->distortion[0], c->distortion[1], c->distortion[2], c->distortion[3], c->distortion[4]);
  }
  std::printf("baseline T = (%.4f, %.4f, %.4f) mm, |T| = %.4f mm\n", res.rig.rightFromLeft.t.x(),
              res.rig.rightFromLeft.t.y(), res.rig.rightFromLeft.t.z(), res.rig.rightFromLeft.t.norm());
}

io::Json cameraJson(const geometry::Intrinsics& c, const std::array<double, 4>& sd) {
  return {
      {"fx", c.K(0, 0)},
      {"fy", c.K(1, 1)},
      {"cx", c.K(0, 2)},
      {"cy", c.K(1, 2)},
      {"std", {sd[0], sd[1], sd[2], sd[3]}},  // of fx, fy, cx, cy
      {"distortion", {c.distortion[0], c.distortion[1], c.distortion[2], c.distortion[3], c.distortion[4]}}};
}

// What printReport prints, as one JSON object.
io::Json reportJson(const geometry::StereoCalibrationResult& res, const geometry::PatternSpec& pattern,
                    std::size_t pairs) {
  io::Json j;
  j["pattern"] = {{"kind", geometry::toString(pattern.kind)},
                  {"grid", {pattern.grid.width, pattern.grid.height}},
                  {"spacing_mm", pattern.spacing}};
  j["pairs"] = pairs;
  j["used"] = res.usedViews;
  io::Json views = io::Json::array(), rejected = io::Json::array();
  for (const auto& v : res.views) {
    if (v.used)
      views.push_back(
          {{"left", v.left}, {"right", v.right}, {"rms_left_px", v.rmsLeft}, {"rms_right_px", v.rmsRight}});
    else
      rejected.push_back({{"left", v.left}, {"right", v.right}, {"reason", v.reason}});
  }
  j["views"] = views;
  j["rejected"] = rejected;
  j["rms_px"] = res.rms;
  j["left"] = cameraJson(res.rig.left, res.stdLeft);
  j["right"] = cameraJson(res.rig.right, res.stdRight);
  const Eigen::Vector3d& t = res.rig.rightFromLeft.t;
  j["baseline_mm"] = {t.x(), t.y(), t.z()};
  return j;
}

int runCalibrateStereo(const CalibrateStereoArgs& args) {
  const geometry::PatternSpec pattern =
      geometry::patternFromText(args.pattern, args.board, args.square, "--board", "--square");
  const std::string out = args.out;
  io::requireDistinctOutputs({{"--left", args.left}, {"--right", args.right}}, {{"--out", out}});
  geometry::StereoCalibrationOptions options;
  options.minViews = args.minViews;
  options.maxViewError = args.maxViewError;
  options.rectifyAlpha = args.alpha;
  // Fewer free terms for few or frontal views: k3 and p1, p2 are the terms
  // such views fit to noise (CALIB_FIX_K3 keeps k3 = 0, CALIB_ZERO_TANGENT_DIST p1 = p2 = 0).
  if (args.fixK3) options.flags |= cv::CALIB_FIX_K3;
  if (args.zeroTangent) options.flags |= cv::CALIB_ZERO_TANGENT_DIST;
  require(options.rectifyAlpha >= -1 && options.rectifyAlpha <= 1, ErrorCode::InvalidArgument, "--alpha",
          "must be in [0, 1] (or -1 for OpenCV's default scaling)");
  const auto left = expand(args.left, "--left");
  const auto right = expand(args.right, "--right");
  require(left.size() == right.size(), ErrorCode::InvalidArgument, "calibrate-stereo",
          "--left matches " + std::to_string(left.size()) + " files but --right matches " +
              std::to_string(right.size()) + "; pairs are matched in sorted order");

  const auto res = geometry::calibrateStereoFiles(left, right, pattern, options);
  geometry::writeRig(out, res.rig);
  // Written all the same: the numbers may be right for an unusual lens or rig.
  const std::vector<std::string> warnings = geometry::implausibleRig(res.rig);
  if (args.json) {
    io::Json j = reportJson(res, pattern, left.size());
    j["out"] = out;
    j["flags"] = {{"fix_k3", args.fixK3}, {"zero_tangent", args.zeroTangent}};
    j["warnings"] = warnings;
    std::printf("%s\n", io::dumpJson(j).c_str());
  } else {
    printReport(res, pattern, left.size());
    std::printf("wrote %s\n", out.c_str());
  }
  for (const std::string& w : warnings)
    std::fprintf(stderr, "strand: warning: implausible calibration: %s\n", w.c_str());
  return 0;
}

}  // namespace

Command addCalibrateStereo(CLI::App& strand) {
  CLI::App* app = strand.add_subcommand("calibrate-stereo", "a two-camera rig from image pairs of a pattern");
  auto args = std::make_shared<CalibrateStereoArgs>();
  addText(*app, "--left", args->left, "the left images (quote it; pairs are matched in sorted order)")
      ->type_name("GLOB")
      ->required();
  addText(*app, "--right", args->right, "the right images")->type_name("GLOB")->required();
  addText(*app, "--board", args->board, "pattern points per row x rows")->type_name("WxH")->required();
  addFloat(*app, "--square", args->square, "square size or circle pitch in mm")
      ->type_name("MM")
      ->default_str("")
      ->required();
  addText(*app, "--out", args->out, "where the rig is written (FileStorage YAML)")
      ->type_name("rig.yml")
      ->required();
  addText(*app, "--pattern", args->pattern, "chessboard or circles")->type_name("KIND");
  addInt(*app, "--min-views", args->minViews, "fewer usable pairs is an error")->type_name("N");
  addFloat(*app, "--max-view-error", args->maxViewError,
           "drop pairs above this RMS error and calibrate again (0: keep all)")
      ->type_name("PX");
  addFloat(*app, "--alpha", args->alpha,
           "rectification scaling: 0 only valid pixels, 1 all source pixels (-1: OpenCV's default)")
      ->type_name("A");
  app->add_flag("--fix-k3", args->fixK3, "keep the radial term k3 at 0 (OpenCV CALIB_FIX_K3)");
  app->add_flag("--zero-tangent", args->zeroTangent,
                "keep the tangential terms p1, p2 at 0 (OpenCV CALIB_ZERO_TANGENT_DIST)");
  app->add_flag("--json", args->json,
                "print the report as one JSON object (views, intrinsics, baseline, warnings)");
  addMaxPixelsOption(*app);
  return {app, [args] { return runCalibrateStereo(*args); }};
}

}  // namespace strand::cli
