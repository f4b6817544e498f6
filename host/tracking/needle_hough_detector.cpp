#include "strand/tracking/needle/hough_detector.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <opencv2/imgproc.hpp>
#include <sstream>
#include <vector>

#include "needle_ridge_profile.hpp"
#include "strand/error.hpp"
#include "strand/tracking/needle/detection_region.hpp"

namespace strand::tracking::needle {
namespace {

constexpr double kDegree = std::numbers::pi / 180.0;
constexpr double kStep = 0.5;  // px between profile samples along the axis
const std::string kName = "hough";

// The needle axis in region coordinates: origin + s·u, its normal n.
struct Axis {
  Eigen::Vector2d origin, u, n;
  Eigen::Vector2d at(double s) const { return origin + s * u; }
};

// The end of the furthest run of at least options.minTipRun px of shaft (a
// ridge at least `level` bright, options.minContrast above its sides and
// not a line across the axis), searching s in [from, to]; `fallback` when
// there is none.
double furthestRunEnd(const cv::Mat& image, const Axis& axis, double from, double to,
                      const HoughOptions& options, double level, double fallback) {
  double best = fallback, runStart = 0.0;
  bool inRun = false;
  for (double s = from; s <= to + 1e-9; s += kStep) {
    RidgeSample r;
    if (ridgeAt(image, axis.at(s), axis.n, options.profileHalfWidth, r) && r.peak >= level &&
        r.contrast() >= options.minContrast &&
        !crossesAxis(image, axis.at(s), axis.u, options.crossingHalfLength,
                     options.maxRidgeAngleDeg * kDegree, options.minContrast)) {
      if (!inRun) runStart = s;
      inRun = true;
      if (s - runStart + kStep >= options.minTipRun) best = std::max(best, s);
    } else {
      inRun = false;
    }
  }
  return best;
}

// The furthest s in [from, to] where `image` reaches `level` across the axis.
bool furthestAbove(const cv::Mat& image, const Axis& axis, double from, double to, double halfWidth,
                   double level, double& found) {
  for (double s = to; s >= from - 1e-9; s -= kStep) {
    RidgeSample r;
    if (ridgeAt(image, axis.at(s), axis.n, halfWidth, r) && r.peak >= level) {
      found = s;
      return true;
    }
  }
  return false;
}

// How far the axis from s = from stays inside an image of `size`.
double reachInside(const Axis& axis, double from, double to, cv::Size size) {
  double s = from;
  while (s + kStep <= to) {
    const Eigen::Vector2d p = axis.at(s + kStep);
    if (p.x() < 0 || p.y() < 0 || p.x() > size.width - 1 || p.y() > size.height - 1) break;
    s += kStep;
  }
  return s;
}

}  // namespace

void HoughOptions::validate() const {
  const auto check = [](bool ok, const char* field, const char* what) {
    require(ok, ErrorCode::InvalidArgument, std::string("hough option ") + field, what);
  };
  check(std::isfinite(roiMargin) && roiMargin >= 0, "roiMargin", "must be >= 0 px");
  check(medianKernel >= 1 && medianKernel % 2 == 1, "medianKernel", "must be odd and >= 1");
  check(std::isfinite(rho) && rho > 0, "rho", "must be > 0 px");
  check(std::isfinite(thetaStepDeg) && thetaStepDeg > 0 && thetaStepDeg <= 10, "thetaStepDeg",
        "must be in (0, 10]");
  check(votes >= 1, "votes", "must be >= 1");
  check(std::isfinite(minLineLength) && minLineLength >= 0, "minLineLength", "must be >= 0 px");
  check(std::isfinite(maxLineGap) && maxLineGap >= 0, "maxLineGap", "must be >= 0 px");
  check(std::isfinite(maxAngleDifferenceDeg) && maxAngleDifferenceDeg > 0 && maxAngleDifferenceDeg < 90,
        "maxAngleDifferenceDeg", "must be in (0, 90) degrees");
  check(std::isfinite(maxEntryDistance) && maxEntryDistance > 0, "maxEntryDistance", "must be > 0 px");
  check(std::isfinite(extensionReach) && extensionReach >= 0, "extensionReach", "must be >= 0 px");
  check(std::isfinite(profileHalfWidth) && profileHalfWidth >= 0, "profileHalfWidth", "must be >= 0 px");
  check(std::isfinite(minTipRun) && minTipRun > 0, "minTipRun", "must be > 0 px");
  check(std::isfinite(minContrast) && minContrast >= 0, "minContrast", "must be >= 0 grey levels");
  check(std::isfinite(shaftFraction) && shaftFraction >= 0 && shaftFraction <= 1, "shaftFraction",
        "must be in [0, 1]");
  check(std::isfinite(crossingHalfLength) && crossingHalfLength > 0, "crossingHalfLength", "must be > 0 px");
  check(std::isfinite(maxRidgeAngleDeg) && maxRidgeAngleDeg > 0 && maxRidgeAngleDeg <= 90, "maxRidgeAngleDeg",
        "must be in (0, 90] degrees");
  check(std::isfinite(differenceThreshold) && differenceThreshold > 0, "differenceThreshold", "must be > 0");
  check(std::isfinite(differenceReach) && differenceReach >= 0, "differenceReach", "must be >= 0 px");
}

NeedleDetection detectNeedleHough(const cv::Mat& frame, const cv::Mat& previous, const NeedleLine& kinematic,
                                  const HoughOptions& options) {
  options.validate();
  requireDetectorFrames(frame, previous, kName);
  const cv::Rect roi = detectionRegion(kinematic, frame.size(), options.roiMargin);
  const cv::Mat region = filteredRegion(frame, roi, options.medianKernel);
  // Otsu under the skin; nothing above the entry row is needle.
  const double entryRow = kinematic.entry.y() - roi.y;
  const cv::Mat lines8 = options.topHatSize > 1 ? whiteTopHat(region, options.topHatSize) : region;
  const double otsu = otsuBelowEntryRow(region, entryRow);
  cv::Mat mask;
  cv::threshold(lines8, mask, otsuBelowEntryRow(lines8, entryRow), 255, cv::THRESH_BINARY);
  const int skinRows = std::clamp(static_cast<int>(std::floor(entryRow)) + 1, 0, mask.rows);
  mask.rowRange(0, skinRows).setTo(0);
  std::vector<cv::Vec4i> lines;
  cv::HoughLinesP(mask, lines, options.rho, options.thetaStepDeg * kDegree, options.votes,
                  options.minLineLength, options.maxLineGap);
  if (lines.empty()) return noDetection(kName, "no line in the region");

  // The longest line that passes the angle, entry-point and ridge tests, in
  // region coordinates, oriented along the kinematic direction.
  const Eigen::Vector2d offset(roi.x, roi.y);
  const Eigen::Vector2d kinematicEntry = kinematic.entry - offset;
  const Eigen::Vector2d kinematicDirection = kinematic.direction();
  double bestLength = 0.0;
  Eigen::Vector2d bestStart = Eigen::Vector2d::Zero(), bestEnd = bestStart, bestEntry = bestStart;
  int angleFails = 0, entryFails = 0, ridgeFails = 0;
  for (const cv::Vec4i& l : lines) {
    Eigen::Vector2d a(l[0], l[1]), b(l[2], l[3]);
    if ((b - a).dot(kinematicDirection) < 0) std::swap(a, b);
    const Eigen::Vector2d d = b - a;
    const double length = d.norm();
    if (length <= 0) continue;
    if (std::abs(wrapAngle(std::atan2(d.y(), d.x()) - kinematic.angle)) >
        options.maxAngleDifferenceDeg * kDegree) {
      ++angleFails;
      continue;
    }
    const Eigen::Vector2d entry(a.x() + (entryRow - a.y()) * d.x() / d.y(),
                                entryRow);  // d.y != 0: angle passed
    if ((entry - kinematicEntry).norm() > options.maxEntryDistance) {
      ++entryFails;
      continue;
    }
    if (length <= bestLength) continue;
    // The needle is a ridge along the line, not a run of speckle.
    const Axis along{a, d / length, Eigen::Vector2d(-d.y(), d.x()) / length};
    const double contrast = medianContrast(
        [&](double s, RidgeSample& r) {
          return ridgeAt(region, along.at(s), along.n, options.profileHalfWidth, r);
        },
        0.0, length);
    if (contrast < options.minContrast) {
      ++ridgeFails;
      continue;
    }
    bestLength = length;
    bestStart = a;
    bestEnd = b;
    bestEntry = entry;
  }
  if (bestLength <= 0) {
    std::ostringstream s;
    s << "none of " << lines.size() << " lines passes the tests (" << angleFails << " angle, " << entryFails
      << " entry point, " << ridgeFails << " ridge)";
    return noDetection(kName, s.str());
  }

  const Axis axis{bestEntry, (bestEnd - bestStart) / bestLength,
                  Eigen::Vector2d(-(bestEnd - bestStart).y(), (bestEnd - bestStart).x()) / bestLength};
  double tip = (bestEnd - bestEntry).dot(axis.u);
  if (options.extend) {
    // The shaft may be partly invisible: the tip is the end of the furthest
    // bright run along the line up to the kinematic length (plus a reach).
    const double start = (bestStart - bestEntry).dot(axis.u);
    const double to =
        reachInside(axis, tip, std::max(tip, kinematic.length + options.extensionReach), roi.size());
    // The shaft past a gap is as bright as the part the line found.
    const double shaftLevel =
        options.shaftFraction * medianPeak(
                                    [&](double s, RidgeSample& r) {
                                      return ridgeAt(region, axis.at(s), axis.n, options.profileHalfWidth, r);
                                    },
                                    start, tip);
    tip = furthestRunEnd(region, axis, start, to, options, std::max(otsu, shaftLevel), tip);
    if (options.frameDifference && !previous.empty()) {
      // A moving tip changes the most: the furthest changed pixel near the
      // profile's end.
      cv::Mat difference;
      cv::absdiff(region, filteredRegion(previous, roi, options.medianKernel), difference);
      const double far = reachInside(axis, tip, tip + options.differenceReach, roi.size());
      double changed = 0.0;
      if (furthestAbove(difference, axis, tip - options.differenceReach, far, options.profileHalfWidth,
                        options.differenceThreshold, changed))
        tip = changed;
    }
  }
  if (tip <= 0) return noDetection(kName, "the line ends above the entry row");
  return straightDetection(kName, bestEntry + offset, axis.at(tip) + offset);
}

}  // namespace strand::tracking::needle
