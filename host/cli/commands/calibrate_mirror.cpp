// strand calibrate-mirror: the planar mirror of a catadioptric set-up from
// one frame showing a pattern directly and in the mirror
// (geometry/mirror_calibration.hpp), written as FileStorage YAML.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>

#include "strand/cli/commands.hpp"
#include "strand/error.hpp"
#include "strand/geometry/mirror_calibration.hpp"
#include "strand/geometry/rig_io.hpp"

namespace strand::cli {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

std::string required(const Args& args, const std::string& name) {
  auto v = args.value(name);
  require(v.has_value(), ErrorCode::InvalidArgument, "--" + name, "option is required");
  return *v;
}

cv::Rect parseRect(const std::string& text, const std::string& what) {
  const auto v = parseFloatList(text, what);
  require(v.size() == 4, ErrorCode::InvalidArgument, what, "expected x,y,w,h, got '" + text + "'");
  for (float f : v)
    require(f == std::floor(f), ErrorCode::InvalidArgument, what, "expected integers, got '" + text + "'");
  return {int(v[0]), int(v[1]), int(v[2]), int(v[3])};
}

}  // namespace

int cmdCalibrateMirror(int argc, char** argv) {
  Args args(
      argc, argv, 2,
      {"image", "camera", "grid", "spacing", "pattern", "nominal-distance", "nominal-theta", "nominal-phi",
       "out", "direct-region", "mirror-region", "mirror-side", "solver", "step-scale", "max-iterations"},
      {"fixed-pose"});
  require(args.positional().empty(), ErrorCode::InvalidArgument, "calibrate-mirror",
          "unexpected argument '" + (args.positional().empty() ? std::string() : args.positional()[0]) + "'");
  geometry::PatternSpec pattern;
  pattern.kind = geometry::parsePatternKind(args.value("pattern", "circles"));
  pattern.grid = geometry::parseGrid(required(args, "grid"), "--grid");
  pattern.spacing = parseFloat(required(args, "spacing"), "--spacing");
  require(pattern.spacing > 0, ErrorCode::InvalidArgument, "--spacing", "must be > 0");
  geometry::validatePattern(pattern);
  const std::string out = required(args, "out");
  const geometry::Intrinsics camera = geometry::readCamera(required(args, "camera"));

  const std::string imagePath = required(args, "image");
  require(std::filesystem::exists(imagePath), ErrorCode::Io, imagePath, "no such file");
  const cv::Mat frame = cv::imread(imagePath, cv::IMREAD_GRAYSCALE);
  require(!frame.empty(), ErrorCode::Io, imagePath, "cannot read image (unknown format or corrupt file)");
  require(frame.cols == camera.width && frame.rows == camera.height, ErrorCode::InvalidArgument, imagePath,
          "image is " + std::to_string(frame.cols) + "x" + std::to_string(frame.rows) +
              " but the camera was calibrated at " + std::to_string(camera.width) + "x" +
              std::to_string(camera.height));

  const std::string side = args.value("mirror-side", "right");
  require(side == "right" || side == "left", ErrorCode::InvalidArgument, "--mirror-side",
          "expected right or left");
  geometry::ViewRegions regions = geometry::defaultRegions(frame.size(), side == "right");
  if (auto r = args.value("direct-region")) regions.direct = parseRect(*r, "--direct-region");
  if (auto r = args.value("mirror-region")) regions.mirror = parseRect(*r, "--mirror-region");
  const geometry::SplitFrame split = geometry::splitCatadioptric(frame, regions);

  std::vector<Eigen::Vector2d> direct, mirrored;
  std::string why;
  require(geometry::detectPattern(split.direct, pattern, &direct, &why), ErrorCode::InvalidArgument,
          "direct region", "too few pattern detections: " + why);
  require(geometry::detectPattern(split.mirror, pattern, &mirrored, &why), ErrorCode::InvalidArgument,
          "mirror region", "too few pattern detections: " + why);
  for (auto& p : direct) p = geometry::directToFrame(split, p);
  for (auto& p : mirrored) p = geometry::mirrorToFrame(split, p);

  geometry::MirrorCalibrationOptions options;
  const std::string solver = args.value("solver", "lm");
  require(solver == "lm" || solver == "gn", ErrorCode::InvalidArgument, "--solver", "expected lm or gn");
  options.solver =
      solver == "lm" ? geometry::MirrorSolver::LevenbergMarquardt : geometry::MirrorSolver::GaussNewton;
  options.stepScale = args.number("step-scale", 1.0f);
  options.maxIterations = args.integer("max-iterations", options.maxIterations);
  options.refinePose = !args.flag("fixed-pose");
  std::optional<geometry::MirrorParams> nominal;
  if (auto d = args.value("nominal-distance")) {
    geometry::MirrorParams x;
    x.r = parseFloat(*d, "--nominal-distance") * 1000.0;  // metres -> mm, the pattern's unit
    require(x.r > 0, ErrorCode::InvalidArgument, "--nominal-distance", "must be > 0");
    x.theta = args.number("nominal-theta", 0.0f) * kDeg;
    x.phi = args.number("nominal-phi", 45.0f) * kDeg;
    nominal = x;
  } else {
    require(!args.value("nominal-theta") && !args.value("nominal-phi"), ErrorCode::InvalidArgument,
            "--nominal-theta/--nominal-phi", "need --nominal-distance (without it the start is estimated)");
  }

  int labelling = 0;
  const auto c =
      geometry::calibrateMirrorFromGrid(camera, pattern, direct, mirrored, nominal, options, &labelling);
  std::printf("calibrate-mirror: %s %dx%d found directly and in the mirror (mirror labelling %d)\n",
              geometry::toString(pattern.kind), pattern.grid.width, pattern.grid.height, labelling);
  std::printf("start (%s): theta %.4f deg, phi %.4f deg, r %.3f mm\n", nominal ? "nominal" : "closed form",
              c.initial.theta / kDeg, c.initial.phi / kDeg, c.initial.r);
  std::printf("mirror: theta %.5f deg (+- %.5f), phi %.5f deg (+- %.5f), d %.4f mm (+- %.4f)\n",
              c.params.theta / kDeg, c.stdDev(0) / kDeg, c.params.phi / kDeg, c.stdDev(1) / kDeg, c.distance,
              c.stdDev(2));
  std::printf("normal: (%.6f, %.6f, %.6f)\n", c.normal.x(), c.normal.y(), c.normal.z());
  std::printf("residual: direct %.4f px, mirror %.4f px RMS; %d iterations, %s\n", c.rmsDirect, c.rmsMirror,
              c.iterations, c.converged ? "converged" : "NOT converged");
  require(c.converged, ErrorCode::InvalidArgument, "calibrate-mirror",
          "did not converge in " + std::to_string(c.iterations) +
              " iterations (try --solver lm, a smaller --step-scale, or a closer --nominal-distance); "
              "nothing written");
  geometry::MirrorFile file;
  file.params = c.params;
  file.rmsDirect = c.rmsDirect;
  file.rmsMirror = c.rmsMirror;
  file.iterations = c.iterations;
  file.converged = c.converged;
  geometry::writeMirror(out, file);
  std::printf("wrote %s\n", out.c_str());
  return 0;
}

}  // namespace strand::cli
