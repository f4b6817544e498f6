// strand calibrate-mirror: the planar mirror of a catadioptric set-up from
// one frame showing a pattern directly and in the mirror
// (geometry/mirror_calibration.hpp), written as FileStorage YAML.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>

#include "strand/cli/commands.hpp"
#include "strand/error.hpp"
#include "strand/geometry/calibration_plausibility.hpp"
#include "strand/geometry/mirror_calibration.hpp"
#include "strand/geometry/mirror_side.hpp"
#include "strand/geometry/rig_io.hpp"
#include "strand/io/checked_file.hpp"
#include "strand/io/distinct_paths.hpp"
#include "strand/io/json.hpp"
#include "strand/io/library_messages.hpp"
#include "strand/stage_registry.hpp"

namespace strand::cli {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

cv::Rect parseRect(const std::string& text, const std::string& what) {
  const auto v = parseFloatList(text, what);
  require(v.size() == 4, ErrorCode::InvalidArgument, what, "expected x,y,w,h, got '" + text + "'");
  for (float f : v)
    require(f == std::floor(f), ErrorCode::InvalidArgument, what, "expected integers, got '" + text + "'");
  return {int(v[0]), int(v[1]), int(v[2]), int(v[3])};
}

std::string rectText(const cv::Rect& r) {
  return std::to_string(r.x) + "," + std::to_string(r.y) + "," + std::to_string(r.width) + "," +
         std::to_string(r.height);
}

std::string millimetres(double mm) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.0f mm", mm);
  return buf;
}

// The start of the refinement without --nominal-distance is estimated;
// these are the angles a given distance comes with by default.
constexpr float kNominalTheta = 0.0f, kNominalPhi = 45.0f;
constexpr float kMaxNominalDistanceM = 10.0f;

struct CalibrateMirrorArgs {
  std::string image, camera, grid, out, pattern = "circles", mirrorSide = "right", solver = "lm";
  float spacing = 0;
  std::optional<std::string> directRegion, mirrorRegion;
  float stepScale = 1.0f;
  int maxIterations = geometry::MirrorCalibrationOptions{}.maxIterations;
  bool fixedPose = false, json = false;
  std::optional<float> nominalDistance, nominalTheta, nominalPhi;
};

int runCalibrateMirror(const CalibrateMirrorArgs& args) {
  const geometry::PatternSpec pattern =
      geometry::patternFromText(args.pattern, args.grid, args.spacing, "--grid", "--spacing");
  // The solver's options and start first: a bad value is refused before any file is read.
  geometry::MirrorCalibrationOptions options;
  const std::string solver = args.solver;
  require(solver == "lm" || solver == "gn", ErrorCode::InvalidArgument, "--solver", "expected lm or gn");
  options.solver =
      solver == "lm" ? geometry::MirrorSolver::LevenbergMarquardt : geometry::MirrorSolver::GaussNewton;
  options.stepScale = args.stepScale;
  options.maxIterations = args.maxIterations;
  options.refinePose = !args.fixedPose;
  std::optional<geometry::MirrorParams> nominal;
  if (args.nominalDistance) {
    geometry::MirrorParams x;
    x.r = *args.nominalDistance * 1000.0;  // metres -> mm, the pattern's unit
    // A mirror beside the camera is centimetres away; 1e30 m only sends the
    // solver to a "converged" nonsense (issue 13, item 7).
    require(x.r > 0 && *args.nominalDistance <= kMaxNominalDistanceM, ErrorCode::InvalidArgument,
            "--nominal-distance",
            "must be in (0, " + paramText(kMaxNominalDistanceM) + "] metres, got " +
                paramText(*args.nominalDistance));
    x.theta = args.nominalTheta.value_or(kNominalTheta) * kDeg;
    x.phi = args.nominalPhi.value_or(kNominalPhi) * kDeg;
    nominal = x;
  } else {
    require(!args.nominalTheta && !args.nominalPhi, ErrorCode::InvalidArgument,
            "--nominal-theta/--nominal-phi", "need --nominal-distance (without it the start is estimated)");
  }
  const std::string out = args.out;
  io::requireDistinctOutputs({{"--image", args.image}, {"--camera", args.camera}}, {{"--out", out}});
  const geometry::Intrinsics camera = geometry::readCamera(args.camera);

  const std::string imagePath = args.image;
  require(std::filesystem::exists(imagePath), ErrorCode::Io, imagePath, "no such file");
  io::checkImageFile(imagePath);  // regular, complete, within the pixel cap
  const cv::Mat frame = io::decodeImageFile(imagePath, cv::IMREAD_GRAYSCALE);
  require(frame.cols == camera.width && frame.rows == camera.height, ErrorCode::InvalidArgument, imagePath,
          "image is " + std::to_string(frame.cols) + "x" + std::to_string(frame.rows) +
              " but the camera was calibrated at " + std::to_string(camera.width) + "x" +
              std::to_string(camera.height));

  const std::string side = args.mirrorSide;
  require(side == "right" || side == "left", ErrorCode::InvalidArgument, "--mirror-side",
          "expected right or left");
  geometry::ViewRegions regions = geometry::defaultRegions(frame.size(), side == "right");
  if (args.directRegion) regions.direct = parseRect(*args.directRegion, "--direct-region");
  if (args.mirrorRegion) regions.mirror = parseRect(*args.mirrorRegion, "--mirror-region");
  const geometry::SplitFrame split = geometry::splitCatadioptric(frame, regions);

  std::vector<Eigen::Vector2d> direct, mirrored;
  std::string whyDirect, whyMirror;
  const bool foundDirect = geometry::detectPattern(split.direct, pattern, &direct, &whyDirect);
  const bool foundMirror = geometry::detectPattern(split.mirror, pattern, &mirrored, &whyMirror);
  const bool ownRegions = args.directRegion || args.mirrorRegion;
  const std::string other = side == "right" ? "left" : "right";
  const std::string swapHint =
      ownRegions ? "swap --direct-region and --mirror-region" : "try --mirror-side " + other;
  const std::string searched = std::string(geometry::toString(pattern.kind)) + " " +
                               std::to_string(pattern.grid.width) + "x" + std::to_string(pattern.grid.height);
  // The finder's own words, when they add to "not found" (an OpenCV failure).
  const auto detail = [](const std::string& why) {
    return why.find("not found") == std::string::npos ? " (" + why + ")" : std::string();
  };
  if (!foundDirect) {
    // The direct view must show the pattern; found only in the other region,
    // the regions are probably the wrong way round.
    throw Error(ErrorCode::InvalidArgument, "direct region " + rectText(regions.direct),
                "too few pattern detections: no " + searched + " grid found" + detail(whyDirect) +
                    (foundMirror ? "; it is found in the mirror region " + rectText(regions.mirror) +
                                       ": is the mirror on the other side? " + swapHint
                                 : ""));
  }
  require(foundMirror, ErrorCode::InvalidArgument, "mirror region " + rectText(regions.mirror),
          "too few pattern detections: no " + searched + " grid found" + detail(whyMirror) +
              "; the pattern must be seen directly and in the mirror");
  for (auto& p : direct) p = geometry::directToFrame(split, p);
  for (auto& p : mirrored) p = geometry::mirrorToFrame(split, p);

  // A mirror image is always farther from the camera than its object
  // (geometry/mirror_side.hpp): a nearer "mirror" view means the regions
  // are the wrong way round, and the calibration would be meaningless.
  const geometry::MirrorSideCheck sideCheck = geometry::checkMirrorSide(camera, pattern, direct, mirrored);
  require(!sideCheck.swapped, ErrorCode::InvalidArgument, ownRegions ? "--direct-region" : "--mirror-side",
          "wrong side: the pattern in the direct region " + rectText(regions.direct) + " is " +
              millimetres(sideCheck.directDistance) + " from the camera, farther than in the mirror region " +
              rectText(regions.mirror) + " (" + millimetres(sideCheck.mirrorDistance) +
              "), but a mirror image is always farther than the object; " + swapHint);

  int labelling = 0;
  const auto c =
      geometry::calibrateMirrorFromGrid(camera, pattern, direct, mirrored, nominal, options, &labelling);
  if (args.json) {
    io::Json j;
    j["pattern"] = {{"kind", geometry::toString(pattern.kind)},
                    {"grid", {pattern.grid.width, pattern.grid.height}},
                    {"spacing_mm", io::jsonFloat(args.spacing)}};
    j["mirror_labelling"] = labelling;
    j["pattern_distance_mm"] = {{"direct", sideCheck.directDistance}, {"mirror", sideCheck.mirrorDistance}};
    j["start"] = {{"kind", nominal ? "nominal" : "closed form"},
                  {"theta_deg", c.initial.theta / kDeg},
                  {"phi_deg", c.initial.phi / kDeg},
                  {"r_mm", c.initial.r}};
    j["mirror"] = {{"theta_deg", c.params.theta / kDeg},
                   {"theta_sd_deg", c.stdDev(0) / kDeg},
                   {"phi_deg", c.params.phi / kDeg},
                   {"phi_sd_deg", c.stdDev(1) / kDeg},
                   {"d_mm", c.distance},
                   {"d_sd_mm", c.stdDev(2)},
                   {"normal", {c.normal.x(), c.normal.y(), c.normal.z()}}};
    j["residual_px"] = {{"direct", c.rmsDirect}, {"mirror", c.rmsMirror}};
    j["iterations"] = c.iterations;
    j["converged"] = c.converged;
    j["out"] = c.converged ? io::Json(out) : io::Json();
    std::printf("%s\n", io::dumpJson(j).c_str());
  } else {
    std::printf("calibrate-mirror: %s %dx%d found directly and in the mirror (mirror labelling %d)\n",
                geometry::toString(pattern.kind), pattern.grid.width, pattern.grid.height, labelling);
    std::printf(
        "pattern distance: direct %.1f mm, mirror %.1f mm (the mirror image is farther: sides agree)\n",
        sideCheck.directDistance, sideCheck.mirrorDistance);
    std::printf("start (%s): theta %.4f deg, phi %.4f deg, r %.3f mm\n", nominal ? "nominal" : "closed form",
                c.initial.theta / kDeg, c.initial.phi / kDeg, c.initial.r);
    std::printf("mirror: theta %.5f deg (+- %.5f), phi %.5f deg (+- %.5f), d %.4f mm (+- %.4f)\n",
                c.params.theta / kDeg, c.stdDev(0) / kDeg, c.params.phi / kDeg, c.stdDev(1) / kDeg,
                c.distance, c.stdDev(2));
    std::printf("normal: (%.6f, %.6f, %.6f)\n", c.normal.x(), c.normal.y(), c.normal.z());
    std::printf("residual: direct %.4f px, mirror %.4f px RMS; %d iterations, %s\n", c.rmsDirect, c.rmsMirror,
                c.iterations, c.converged ? "converged" : "NOT converged");
  }
  require(c.converged, ErrorCode::InvalidArgument, "calibrate-mirror",
          "did not converge in " + std::to_string(c.iterations) +
              " iterations (try --solver lm, a smaller --step-scale, or a closer --nominal-distance); "
              "nothing written");
  const std::vector<std::string> absurd = geometry::implausibleMirror(c, sideCheck.mirrorDistance);
  std::string why;
  for (const std::string& a : absurd) why += (why.empty() ? "" : "; ") + a;
  require(absurd.empty(), ErrorCode::InvalidArgument, "calibrate-mirror",
          "converged to an implausible result: " + why + "; nothing written");
  geometry::MirrorFile file;
  file.params = c.params;
  file.rmsDirect = c.rmsDirect;
  file.rmsMirror = c.rmsMirror;
  file.iterations = c.iterations;
  file.converged = c.converged;
  geometry::writeMirror(out, file);
  if (!args.json) std::printf("wrote %s\n", out.c_str());
  return 0;
}

}  // namespace

Command addCalibrateMirror(CLI::App& strand) {
  CLI::App* app = strand.add_subcommand(
      "calibrate-mirror", "a planar mirror from one frame showing a pattern directly and in the mirror");
  auto args = std::make_shared<CalibrateMirrorArgs>();
  addText(*app, "--image", args->image, "the frame (its size must be the camera's)")
      ->type_name("IMG")
      ->required();
  addText(*app, "--camera", args->camera, "the camera's intrinsics (FileStorage YAML)")
      ->type_name("cam.yml")
      ->required();
  addText(*app, "--grid", args->grid, "pattern points per row x rows")->type_name("WxH")->required();
  addFloat(*app, "--spacing", args->spacing, "pattern pitch in mm")
      ->type_name("MM")
      ->default_str("")
      ->required();
  addText(*app, "--out", args->out, "where the mirror is written (FileStorage YAML)")
      ->type_name("mirror.yml")
      ->required();
  addText(*app, "--pattern", args->pattern, "circles or chessboard")->type_name("KIND");
  addText(*app, "--mirror-side", args->mirrorSide, "which half of the frame shows the mirror: right or left")
      ->type_name("SIDE");
  addText(*app, "--direct-region", args->directRegion,
          "the direct view's rectangle (default: by --mirror-side)")
      ->type_name("x,y,w,h");
  addText(*app, "--mirror-region", args->mirrorRegion,
          "the mirror view's rectangle (default: by --mirror-side)")
      ->type_name("x,y,w,h");
  addText(*app, "--solver", args->solver, "lm (Levenberg-Marquardt) or gn (Gauss-Newton)")
      ->type_name("lm|gn");
  addFloat(*app, "--step-scale", args->stepScale, "Gauss-Newton step scale lambda, in (0, 1]")
      ->type_name("L");
  addInt(*app, "--max-iterations", args->maxIterations, "iteration limit")->type_name("N");
  app->add_flag("--json", args->json, "print the result as one JSON object instead of the text lines");
  app->add_flag("--fixed-pose", args->fixedPose,
                "keep the pattern pose of the direct view, refine the mirror only");
  addFloat(*app, "--nominal-distance", args->nominalDistance,
           "start from a mirror this far away in metres (default: a closed-form start)")
      ->type_name("M");
  addFloat(*app, "--nominal-theta", args->nominalTheta,
           "start angle theta in degrees (needs --nominal-distance)")
      ->type_name("DEG")
      ->default_str(paramText(kNominalTheta));
  addFloat(*app, "--nominal-phi", args->nominalPhi, "start angle phi in degrees (needs --nominal-distance)")
      ->type_name("DEG")
      ->default_str(paramText(kNominalPhi));
  addMaxPixelsOption(*app);
  return {app, [args] { return runCalibrateMirror(*args); }};
}

}  // namespace strand::cli
