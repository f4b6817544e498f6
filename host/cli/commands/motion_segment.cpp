// strand motion-segment FRAME1 FRAME2 OUT_MASK.png [options]
// Chen's tissue-motion needle localisation (thesis section 4.1.3): Brox flow
// -> robust global affine motion removed -> min-cut moving/static mask ->
// principal axis and tip.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "strand/cli/commands.hpp"
#include "strand/error.hpp"
#include "strand/io/image_io.hpp"
#include "strand/io/json.hpp"
#include "strand/motion/affine_motion.hpp"
#include "strand/motion/motion_segmentation.hpp"
#include "strand/motion/region_axis.hpp"
#include "strand/optical_flow.hpp"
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
  int channel = -1;
  bool json = false;
};

}  // namespace

static int runMotionSegment(const MotionSegmentArgs& args) {
  require(args.frame1 && args.frame2 && args.mask, ErrorCode::InvalidArgument, "motion-segment",
          "expected FRAME1 FRAME2 OUT_MASK.png (strand motion-segment FRAME1 FRAME2 OUT_MASK.png [options])");
  const std::string frame1Path = *args.frame1, frame2Path = *args.frame2, maskPath = *args.mask;
  // Check everything cheap before the flow, so a typo costs nothing.
  require(std::filesystem::path(maskPath).extension() == ".png", ErrorCode::InvalidArgument, maskPath,
          "the mask output must be a .png file");
  for (const auto& [name, p] :
       {std::pair{"flow-out", &args.flowOut}, std::pair{"residual-out", &args.residualOut}}) {
    if (*p) {
      const auto ext = std::filesystem::path(**p).extension();
      require(ext == ".tif" || ext == ".tiff", ErrorCode::InvalidArgument, "--" + std::string(name),
              "must be a .tif or .tiff file");
    }
  }
  motion::MotionSegmentationParams seg = args.seg;
  if (args.temporalAlpha) seg.alpha = *args.temporalAlpha;
  if (const auto& d = args.direction) {
    const std::vector<float> xy = parseFloatList(*d, "--direction");
    require(xy.size() == 2, ErrorCode::InvalidArgument, "--direction", "expected dx,dy (two numbers)");
    require(std::hypot(xy[0], xy[1]) > 0, ErrorCode::InvalidArgument, "--direction", "must not be zero");
    seg.direction = Eigen::Vector2d(xy[0], xy[1]).normalized();
  }
  require(!args.temporalAlpha || args.previous, ErrorCode::InvalidArgument, "--temporal-alpha",
          "needs --previous MASK (the previous frame's moving-pixel mask)");
  seg.validate();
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

  // A pixel whose flow leaves the frame has no match in frame 2; its flow
  // is the method's extrapolation (often large at the borders), so it takes
  // part in neither the affine fit nor the segmentation.
  const auto t1 = Clock::now();
  const motion::LabelMask valid = motion::flowTargetsInFrame(flow);
  const motion::AffineFitResult affine = motion::fitAffineMotion(flow, {}, valid);
  const Image residual = motion::subtractAffine(flow, affine.motion);
  const double affineMs = msSince(t1);

  const auto t2 = Clock::now();
  const motion::MotionSegmentation s = motion::segmentMotion(residual, seg, {previous, valid});
  const double segMs = msSince(t2);

  // The axis is oriented towards the insertion direction when given, else
  // towards the mean residual flow of the region (the tissue is dragged
  // along the insertion).
  const auto t3 = Clock::now();
  Eigen::Vector2d reference = Eigen::Vector2d::Zero();
  if (seg.direction) {
    reference = *seg.direction;
  } else {
    for (int y = 0; y < residual.height(); ++y)
      for (int x = 0; x < residual.width(); ++x)
        if (s.mask.at(x, y)) reference += Eigen::Vector2d(residual.at(x, y, 0), residual.at(x, y, 1));
  }
  const motion::RegionAxis axis = motion::regionAxis(s.mask, reference);
  const double axisMs = msSince(t3);

  motion::writeMaskPicture(maskPath, s.mask);
  if (args.flowOut) io::writeFloatTiff(*args.flowOut, flow);
  if (args.residualOut) io::writeFloatTiff(*args.residualOut, residual);

  const auto& a = affine.motion.a;
  if (args.json) {
    io::Json j = io::Json::object();
    j["frame1"] = frame1Path;
    j["frame2"] = frame2Path;
    j["mask"] = maskPath;
    j["width"] = frame1.width();
    j["height"] = frame1.height();
    j["backend"] = toString(backend->kind());
    j["device"] = backend->info().name;
    io::Json aj = io::Json::object();
    aj["a"] = a;
    aj["valid_pixels"] = affine.validPixels;
    aj["inlier_fraction"] = affine.inlierFraction;
    aj["scale_px"] = affine.scale;
    aj["iterations"] = affine.iterations();
    aj["huber_iterations"] = affine.huberIterations;
    aj["tukey_iterations"] = affine.tukeyIterations;
    aj["converged"] = affine.converged;
    j["affine"] = std::move(aj);
    io::Json sj = io::Json::object();
    sj["mode"] = seg.direction ? "directed" : "undirected";
    if (seg.direction) sj["direction"] = vec(*seg.direction);
    sj["lambda"] = seg.lambda;
    sj["k"] = seg.k;
    sj["alpha"] = seg.alpha;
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
    tj["affine"] = affineMs;
    tj["segmentation"] = segMs;
    tj["axis"] = axisMs;
    tj["total"] = flowMs + affineMs + segMs + axisMs;
    j["timings_ms"] = std::move(tj);
    std::printf("%s\n", io::dumpJson(j, 2).c_str());
    return 0;
  }
  std::printf(
      "%s -> %s: %dx%d on %s (%s); affine u = %.4g %+.4g x %+.4g y, v = %.4g %+.4g x %+.4g y, "
      "inliers %.1f%%; moving %zu px",
      frame1Path.c_str(), frame2Path.c_str(), frame1.width(), frame1.height(), toString(backend->kind()),
      backend->info().name.c_str(), a[0], a[1], a[2], a[3], a[4], a[5], 100.0 * affine.inlierFraction,
      s.movingPixels);
  if (axis.valid()) {
    std::printf("; axis (%.3f, %.3f) tip (%.1f, %.1f)", axis.direction.x(), axis.direction.y(), axis.tip.x(),
                axis.tip.y());
  } else {
    std::printf("; axis %s", motion::toString(axis.status));
  }
  std::printf("; flow %.1f ms, affine %.1f ms, segmentation %.1f ms, axis %.2f ms\n", flowMs, affineMs, segMs,
              axisMs);
  return 0;
}

Command addMotionSegment(CLI::App& strand) {
  CLI::App* app = strand.add_subcommand(
      "motion-segment",
      "tissue-motion needle localisation (Chen 4.1.3): flow, affine removal, min-cut, axis");
  auto args = std::make_shared<MotionSegmentArgs>();
  addText(*app, "FRAME1", args->frame1, "the first frame")->type_name("");
  addText(*app, "FRAME2", args->frame2, "the second frame, of the same size")->type_name("");
  addText(*app, "OUT_MASK.png", args->mask, "the moving-pixel mask")->type_name("");
  addBackendOptions(*app, args->device);
  addChannelOption(*app, args->channel);
  addText(*app, "--direction", args->direction, "the insertion direction (default: undirected)")
      ->type_name("dx,dy");
  addFloat(*app, "--lambda", args->seg.lambda, "weight of the neighbour cost")->type_name("L");
  addFloat(*app, "--k", args->seg.k, "scale of the motion likelihood")->type_name("K");
  addText(*app, "--previous", args->previous, "the previous frame's mask, for the temporal prior")
      ->type_name("MASK.png");
  addFloat(*app, "--temporal-alpha", args->temporalAlpha,
           "temporal prior: the motion likelihood times A where --previous is 1 (needs --previous)")
      ->type_name("A")
      ->default_str(paramText(args->seg.alpha));
  addText(*app, "--flow-out", args->flowOut, "also write the flow as a 2-channel float TIFF")
      ->type_name("F.tif");
  addText(*app, "--residual-out", args->residualOut, "also write the flow less the affine motion")
      ->type_name("F.tif");
  app->add_flag("--json", args->json, "print JSON instead of one line");
  // --alpha is the flow's smoothness; the temporal prior's is --temporal-alpha.
  addFlowOptions(*app, args->flow);
  return {app, [args] { return runMotionSegment(*args); }};
}

}  // namespace strand::cli
