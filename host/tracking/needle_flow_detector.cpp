#include "strand/tracking/needle/needle_flow_detector.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include "strand/error.hpp"
#include "strand/motion/affine_motion.hpp"
#include "strand/motion/region_axis.hpp"

namespace strand::tracking::needle {
namespace {

using Clock = std::chrono::steady_clock;
double msSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

constexpr double kDegree = std::numbers::pi / 180.0;

// One decimal: "23.9", not std::to_string's "23.863791".
std::string oneDecimal(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%.1f", v);
  return text;
}

std::string sizeText(int width, int height) {
  return std::to_string(width) + "x" + std::to_string(height);
}

// The 8-connected regions of `mask`: a label per pixel (-1 outside) and each
// region's pixels.
struct Regions {
  std::vector<int> label;
  std::vector<std::vector<Eigen::Vector2i>> pixels;
};

Regions connectedRegions(const motion::LabelMask& mask) {
  const int w = mask.width(), h = mask.height();
  Regions out;
  out.label.assign(mask.pixelCount(), -1);
  std::vector<Eigen::Vector2i> stack;
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      if (!mask.at(x, y) || out.label[static_cast<std::size_t>(y) * w + x] >= 0) continue;
      const int id = static_cast<int>(out.pixels.size());
      out.pixels.emplace_back();
      stack.assign(1, {x, y});
      out.label[static_cast<std::size_t>(y) * w + x] = id;
      while (!stack.empty()) {
        const Eigen::Vector2i p = stack.back();
        stack.pop_back();
        out.pixels[id].push_back(p);
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx) {
            const int qx = p.x() + dx, qy = p.y() + dy;
            if (qx < 0 || qy < 0 || qx >= w || qy >= h || !mask.at(qx, qy)) continue;
            int& l = out.label[static_cast<std::size_t>(qy) * w + qx];
            if (l >= 0) continue;
            l = id;
            stack.push_back({qx, qy});
          }
      }
    }
  }
  return out;
}

// Angle between two unit vectors, radians in [0, pi].
double angleBetween(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return std::acos(std::clamp(a.dot(b), -1.0, 1.0));
}

void requireKinematic(const NeedleLine& k) {
  require(k.entry.allFinite() && std::isfinite(k.angle) && std::isfinite(k.length),
          ErrorCode::InvalidArgument, "flow detector", "kinematic estimate must be finite");
}

}  // namespace

void FlowDetectorParams::validate() const {
  flow.validate();
  motion::MotionSegmentationParams seg = segmentation;
  seg.direction.reset();
  seg.validate();
  const auto positive = [](double v, const char* name) {
    require(std::isfinite(v) && v > 0, ErrorCode::InvalidArgument, std::string("flow detector ") + name,
            "must be finite and > 0, got " + oneDecimal(v));
  };
  positive(searchRadiusPx, "searchRadiusPx");
  positive(tipCorridorPx, "tipCorridorPx");
  positive(maxAngleDifferenceDeg, "maxAngleDifferenceDeg");
  require(maxAngleDifferenceDeg <= 90, ErrorCode::InvalidArgument, "flow detector maxAngleDifferenceDeg",
          "must be <= 90 degrees (the axis is signed towards the kinematics), got " +
              oneDecimal(maxAngleDifferenceDeg));
  require(minAreaPx >= 2, ErrorCode::InvalidArgument, "flow detector minAreaPx",
          "must be >= 2 (one pixel has no axis)");
}

FlowNeedleDetector::FlowNeedleDetector(Backend& backend, const FlowDetectorParams& params)
    : backend_(backend), params_(params) {
  params_.validate();
}

void FlowNeedleDetector::reset() {
  previous_ = {};
  trace_ = {};
}

NeedleDetection FlowNeedleDetector::detect(const Image& previous, const Image& current,
                                           const NeedleLine& kinematic) {
  validateImage(previous, 1, "flow detector: previous frame");
  validateImage(current, 1, "flow detector: current frame");
  require(previous.width() == current.width() && previous.height() == current.height(),
          ErrorCode::InvalidImage, "flow detector",
          "frames differ in size: " + sizeText(previous.width(), previous.height()) + " vs " +
              sizeText(current.width(), current.height()));
  requireKinematic(kinematic);
  params_.flow.validate(current.width(), current.height());
  const auto t0 = Clock::now();
  const Image flow = estimateFlow(backend_, previous, current, params_.flow);
  const double flowMs = msSince(t0);
  NeedleDetection d = detectFromFlow(flow, kinematic);
  trace_.flowMs = flowMs;
  return d;
}

NeedleDetection FlowNeedleDetector::detectFromFlow(const Image& flow, const NeedleLine& kinematic) {
  require(!flow.empty(), ErrorCode::InvalidImage, "flow detector: flow", "image is empty");
  require(flow.channels() == 2, ErrorCode::InvalidImage, "flow detector: flow",
          "expected 2 channels (u, v), got " + std::to_string(flow.channels()));
  requireKinematic(kinematic);
  const int w = flow.width(), h = flow.height();
  require(previous_.empty() || (previous_.width() == w && previous_.height() == h), ErrorCode::InvalidImage,
          "flow detector",
          "frame size changed from " + sizeText(previous_.width(), previous_.height()) + " to " +
              sizeText(w, h) + " (reset() starts a new sequence)");
  trace_ = {};

  // Steps 2-3: the probe's affine motion out, then the min-cut labelling
  // along the kinematic direction. Pixels whose flow leaves the frame carry
  // no evidence (as in strand motion-segment).
  const auto t1 = Clock::now();
  const motion::LabelMask valid = motion::flowTargetsInFrame(flow);
  const motion::AffineFitResult affine = motion::fitAffineMotion(flow, {}, valid);
  const Image residual = motion::subtractAffine(flow, affine.motion);
  trace_.affineMs = msSince(t1);

  const Eigen::Vector2d kDir = kinematic.direction();
  const auto t2 = Clock::now();
  motion::MotionSegmentationParams seg = params_.segmentation;
  seg.direction = kDir;
  const motion::LabelMask prior = params_.temporalPrior ? previous_ : motion::LabelMask{};
  motion::MotionSegmentation s = motion::segmentMotion(residual, seg, {prior, valid});
  trace_.segmentationMs = msSince(t2);
  if (params_.temporalPrior) previous_ = s.mask;
  trace_.moving = std::move(s.mask);

  const auto t3 = Clock::now();
  struct Finish {
    FlowDetectorTrace& trace;
    Clock::time_point t;
    ~Finish() { trace.axisMs = msSince(t); }
  } finish{trace_, t3};
  const auto none = [](const std::string& reason) { return noDetection(kName, reason); };
  if (kinematic.length <= 0) return none("the kinematic tip is above the entry row (no needle inserted)");

  // Step 4: the largest region near the kinematic shaft.
  const Regions regions = connectedRegions(trace_.moving);
  trace_.regions = regions.pixels.size();
  if (regions.pixels.empty()) return none("no moving region");
  const std::vector<Eigen::Vector2d> shaft{kinematic.entry, kinematic.tip()};
  int best = -1;
  for (std::size_t r = 0; r < regions.pixels.size(); ++r) {
    if (best >= 0 && regions.pixels[r].size() <= regions.pixels[static_cast<std::size_t>(best)].size())
      continue;
    for (const Eigen::Vector2i& p : regions.pixels[r]) {
      if (distanceToShaft(shaft, p.cast<double>()) <= params_.searchRadiusPx) {
        best = static_cast<int>(r);
        break;
      }
    }
  }
  if (best < 0)
    return none("no moving region within " + oneDecimal(params_.searchRadiusPx) +
                " px of the kinematic needle (" + std::to_string(regions.pixels.size()) + " elsewhere)");
  const std::vector<Eigen::Vector2i>& pixels = regions.pixels[static_cast<std::size_t>(best)];
  trace_.region = motion::LabelMask(w, h);
  for (const Eigen::Vector2i& p : pixels) trace_.region.set(p.x(), p.y(), true);
  if (pixels.size() < params_.minAreaPx)
    return none("moving region too small: " + std::to_string(pixels.size()) + " px < " +
                std::to_string(params_.minAreaPx));

  // Step 5: the principal axis and the mean residual flow, each signed
  // towards the kinematic direction; the one closer to it wins.
  const motion::RegionAxis pca = motion::regionAxis(trace_.region, kDir);
  std::vector<Eigen::Vector2d> candidates;
  if (pca.status == motion::AxisStatus::Ok || pca.status == motion::AxisStatus::NoTip)
    candidates.push_back(pca.direction);
  Eigen::Vector2d meanFlow = Eigen::Vector2d::Zero();
  for (const Eigen::Vector2i& p : pixels)
    meanFlow += Eigen::Vector2d(residual.at(p.x(), p.y(), 0), residual.at(p.x(), p.y(), 1));
  if (params_.requireForwardMotion && meanFlow.dot(kDir) <= 0)
    return none("moving region moves against the insertion (tissue relaxing, or the needle withdrawn)");
  if (meanFlow.norm() > 1e-9)
    candidates.push_back(meanFlow.dot(kDir) < 0 ? -meanFlow.normalized() : meanFlow.normalized());
  if (candidates.empty())
    return none("moving region has no axis (" + std::string(motion::toString(pca.status)) + ")");
  Eigen::Vector2d axis = candidates.front();
  for (const Eigen::Vector2d& c : candidates)
    if (angleBetween(c, kDir) < angleBetween(axis, kDir)) axis = c;
  const double off = angleBetween(axis, kDir) / kDegree;
  if (off > params_.maxAngleDifferenceDeg)
    return none("axis " + oneDecimal(off) + " deg off the kinematic angle (limit " +
                oneDecimal(params_.maxAngleDifferenceDeg) + ")");

  // Step 6: the furthest region pixel along the axis, near it.
  const Eigen::Vector2d centroid = pca.centroid;
  double reach = -std::numeric_limits<double>::infinity();
  for (const Eigen::Vector2i& p : pixels) {
    const Eigen::Vector2d rel = p.cast<double>() - centroid;
    if (std::abs(rel.x() * axis.y() - rel.y() * axis.x()) <= params_.tipCorridorPx)
      reach = std::max(reach, rel.dot(axis));
  }
  if (!std::isfinite(reach)) return none("the axis misses the moving region");
  const Eigen::Vector2d tip = centroid + reach * axis;
  const double angle = std::atan2(axis.y(), axis.x());
  if (std::abs(axis.y()) < 1e-3) return none("axis parallel to the entry row");
  const NeedleLine line = lineFromTip(tip, angle, kinematic.entry.y());
  if (line.length < 1.0) return none("detected tip is not below the entry row");
  NeedleDetection d = straightDetection(kName, line.entry, tip);
  return d;
}

}  // namespace strand::tracking::needle
