// The needle detectors (tracking/needle/hough_detector.hpp,
// weighted_ransac_detector.hpp) on the ultrasound generator's sequences.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <vector>

#include "strand/error.hpp"
#include "strand/eval/synthetic_ultrasound.hpp"
#include "strand/tracking/needle/detection_region.hpp"
#include "strand/tracking/needle/hough_detector.hpp"
#include "strand/tracking/needle/kinematics.hpp"
#include "strand/tracking/needle/weighted_ransac_detector.hpp"
#include "support/test_support.hpp"

namespace strand::tracking::needle {
namespace {

eval::NeedleSceneOptions sceneOptions(double curvature, std::uint32_t seed = 3) {
  eval::NeedleSceneOptions o;
  o.width = 240;
  o.height = 240;
  o.fps = 10.0;
  o.seed = seed;
  o.curvature = curvature;
  return o;
}

// The kinematic estimate a tracker has: the nominal (wrong) calibration on
// the true feedback.
NeedleLine nominalLine(const eval::NeedleScene& scene, int frame) {
  return kinematicLine(scene.nominalParams(), scene.truth(frame).feedback, scene.entryRow());
}

struct SequenceErrors {
  std::vector<double> hough, ransac;
  int houghMissed = 0, ransacMissed = 0, fellBack = 0;
  double mean(const std::vector<double>& v) const {
    double s = 0;
    for (double e : v) s += e;
    return v.empty() ? 0.0 : s / static_cast<double>(v.size());
  }
};

SequenceErrors runSequence(const eval::NeedleScene& scene, int first, int last, int step, bool nominal = true) {
  SequenceErrors out;
  std::vector<Eigen::Vector2d> shaft;
  for (int f = first; f <= last; f += step) {
    const cv::Mat frame = scene.render(f), previous = scene.render(f - 1);
    const eval::NeedleFrameTruth truth = scene.truth(f);
    const NeedleLine kin =
        nominal ? nominalLine(scene, f) : kinematicLine(scene.trueParams(), truth.feedback, scene.entryRow());
    const NeedleDetection hough = detectNeedleHough(frame, previous, kin);
    const NeedleDetection ransac = detectNeedleWeightedRansac(frame, previous, kin, shaft, hough);
    std::printf("frame %d len %.0f: hough %s %.2f | ransac %s %.2f %s %s\n", f, truth.lengthPx,
                hough.ok ? "ok" : "--", (hough.tip - truth.tip).norm(), ransac.ok ? "ok" : "--",
                (ransac.tip - truth.tip).norm(), ransac.fellBack ? "fallback" : "", ransac.reason.c_str());
    if (hough.ok) out.hough.push_back((hough.tip - truth.tip).norm()); else ++out.houghMissed;
    if (ransac.ok) out.ransac.push_back((ransac.tip - truth.tip).norm()); else ++out.ransacMissed;
    out.fellBack += ransac.fellBack ? 1 : 0;
    if (getenv("CHAIN")) shaft = ransac.ok ? ransac.shaft : std::vector<Eigen::Vector2d>{};
  }
  return out;
}

TEST(NeedleDetectors, Explore) {
  for (double curvature : {0.0, 4e-4, 1.5e-3}) {
    const eval::NeedleScene scene(sceneOptions(curvature));
    for (bool nominal : {true, false}) {
    const SequenceErrors e = runSequence(scene, 20, 90, 5, nominal);
    std::printf("curvature %g: hough %.2f (%d missed) ransac %.2f (%d missed, %d fell back)\n", curvature,
                e.mean(e.hough), e.houghMissed, e.mean(e.ransac), e.ransacMissed, e.fellBack);
  }}
}

}  // namespace
}  // namespace strand::tracking::needle
