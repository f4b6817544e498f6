// The needle detectors (tracking/needle/hough_detector.hpp,
// weighted_ransac_detector.hpp) on the ultrasound generator's sequences:
// the Hough tip on a straight needle, no detection without a needle, the
// partial-visibility extension past the shaft's dropout, weighted RANSAC
// against Hough on a bent needle (Chen Table 3.1), the fallback to the line,
// the region, bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <numbers>
#include <opencv2/imgproc.hpp>
#include <string>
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

double mean(const std::vector<double>& v) {
  double sum = 0;
  for (double e : v) sum += e;
  return v.empty() ? 0.0 : sum / static_cast<double>(v.size());
}

// Tip errors (px) of both detectors on frames first..last (every step-th),
// each frame detected on its own: the previous frame for the frame
// difference and w_D, the nominal kinematics as the reference, the Hough
// line as RANSAC's band and fallback.
struct SequenceErrors {
  std::vector<double> hough, ransac;
  int houghMissed = 0, ransacMissed = 0, fellBack = 0;
};

SequenceErrors runSequence(const eval::NeedleScene& scene, int first, int last, int step) {
  SequenceErrors out;
  for (int f = first; f <= last; f += step) {
    const cv::Mat frame = scene.render(f), previous = scene.render(f - 1);
    const eval::NeedleFrameTruth truth = scene.truth(f);
    const NeedleLine kinematic = nominalLine(scene, f);
    const NeedleDetection hough = detectNeedleHough(frame, previous, kinematic);
    const NeedleDetection ransac = detectNeedleWeightedRansac(frame, previous, kinematic, {}, hough);
    if (hough.ok)
      out.hough.push_back((hough.tip - truth.tip).norm());
    else
      ++out.houghMissed;
    if (ransac.ok)
      out.ransac.push_back((ransac.tip - truth.tip).norm());
    else
      ++out.ransacMissed;
    out.fellBack += ransac.fellBack ? 1 : 0;
  }
  return out;
}

// Speckled tissue without a needle: the magnitude of a blurred complex
// Gaussian field (as the generator's), times a layer's echogenicity.
cv::Mat tissueWithoutNeedle(cv::Size size) {
  cv::Mat re(size, CV_32F), im(size, CV_32F), speckle, out;
  cv::RNG rng(7);
  rng.fill(re, cv::RNG::NORMAL, 0.0, 1.0);
  rng.fill(im, cv::RNG::NORMAL, 0.0, 1.0);
  cv::GaussianBlur(re, re, cv::Size(), 0.7);
  cv::GaussianBlur(im, im, cv::Size(), 0.7);
  cv::magnitude(re, im, speckle);
  speckle *= 80.0 / cv::mean(speckle)[0];
  speckle.convertTo(out, CV_8U);
  return out;
}

TEST(NeedleHough, FindsTheTipOfAStraightNeedleWithinAFewPixels) {
  const eval::NeedleScene scene(sceneOptions(0.0));
  const SequenceErrors e = runSequence(scene, 20, 60, 5);
  ASSERT_EQ(e.houghMissed, 0);
  for (double err : e.hough) EXPECT_LT(err, 6.0);
  std::printf("straight needle, frames 20-60: Hough mean tip error %.2f px over %zu frames\n", mean(e.hough),
              e.hough.size());
  EXPECT_LT(mean(e.hough), 4.0);
}

TEST(NeedleHough, ReportsNoDetectionWithoutANeedleOrAwayFromIt) {
  const eval::NeedleScene scene(sceneOptions(0.0));
  const int f = 40;
  const NeedleLine kinematic = nominalLine(scene, f);
  const cv::Mat tissue = tissueWithoutNeedle(cv::Size(240, 240));
  const NeedleDetection none = detectNeedleHough(tissue, cv::Mat(), kinematic);
  EXPECT_FALSE(none.ok) << "tip at " << none.tip.transpose();
  EXPECT_EQ(none.detector, "hough");
  EXPECT_FALSE(none.reason.empty());
  EXPECT_THROW(none.line(), Error);

  // The kinematics pointing 40 degrees steeper, into tissue the needle is not in.
  NeedleLine away = kinematic;
  away.angle += 40.0 * std::numbers::pi / 180.0;
  away.length = 70.0;
  const NeedleDetection elsewhere = detectNeedleHough(scene.render(f), scene.render(f - 1), away);
  EXPECT_FALSE(elsewhere.ok) << "tip at " << elsewhere.tip.transpose() << " truth "
                             << scene.truth(f).tip.transpose();
  EXPECT_FALSE(elsewhere.reason.empty());
}

TEST(NeedleHough, PartialVisibilityExtensionRecoversTheTipPastTheGap) {
  // Frames whose shaft has its dropout between the entry and the tip.
  const eval::NeedleScene scene(sceneOptions(0.0));
  HoughOptions lineOnly;
  lineOnly.extend = false;
  std::vector<double> extended, notExtended;
  for (int f = 50; f <= 90; f += 5) {
    const eval::NeedleFrameTruth truth = scene.truth(f);
    if (truth.visibleFraction >= 0.95 || !truth.tipVisible) continue;
    const cv::Mat frame = scene.render(f), previous = scene.render(f - 1);
    const NeedleDetection with = detectNeedleHough(frame, previous, nominalLine(scene, f));
    const NeedleDetection without = detectNeedleHough(frame, previous, nominalLine(scene, f), lineOnly);
    ASSERT_TRUE(with.ok && without.ok) << "frame " << f;
    extended.push_back((with.tip - truth.tip).norm());
    notExtended.push_back((without.tip - truth.tip).norm());
  }
  ASSERT_GE(extended.size(), 4u);
  std::printf("dropout frames: Hough tip error %.2f px with the extension, %.2f px without (%zu frames)\n",
              mean(extended), mean(notExtended), extended.size());
  EXPECT_LT(mean(extended), 8.0);
  EXPECT_GT(mean(notExtended), 2.0 * mean(extended));
}

TEST(NeedleHough, FrameDifferenceFindsTheTipThatJustMoved) {
  // A drawn needle whose last 6 px are new in this frame and dimmer than
  // the shaft (below the extension's shaft level): only the difference with
  // the previous frame puts the tip there.
  const Eigen::Vector2d entry(30, 20), u = Eigen::Vector2d(3, 2).normalized();
  const Eigen::Vector2d oldTip = entry + 80.0 * u, newTip = entry + 86.0 * u;
  cv::Mat previous(128, 160, CV_8UC1), frame;
  cv::RNG rng(3);
  rng.fill(previous, cv::RNG::NORMAL, 40.0, 3.0);
  const auto point = [](const Eigen::Vector2d& p) { return cv::Point(cvRound(p.x()), cvRound(p.y())); };
  cv::line(previous, point(entry), point(oldTip), cv::Scalar(220), 2);
  frame = previous.clone();
  cv::line(frame, point(oldTip + u), point(newTip), cv::Scalar(120), 2);
  const NeedleLine kinematic = lineFromSegment(entry, entry + 84.0 * u);
  HoughOptions noDifference;
  noDifference.frameDifference = false;
  const NeedleDetection with = detectNeedleHough(frame, previous, kinematic);
  const NeedleDetection without = detectNeedleHough(frame, previous, kinematic, noDifference);
  ASSERT_TRUE(with.ok && without.ok) << with.reason << without.reason;
  std::printf("moved tip: %.2f px off with the frame difference, %.2f px without\n",
              (with.tip - newTip).norm(), (without.tip - newTip).norm());
  EXPECT_LT((with.tip - newTip).norm(), 2.0);
  EXPECT_GT((without.tip - newTip).norm(), 4.0);
}

TEST(NeedleWeightedRansac, HasALowerTipErrorThanHoughOnABentNeedle) {
  // Chen Table 3.1: the Hough line fits part of a bent shaft only. Three
  // tissue seeds, 15 frames each.
  std::vector<double> hough, ransac;
  for (std::uint32_t seed : {1u, 2u, 3u}) {
    const eval::NeedleScene scene(sceneOptions(1.5e-3, seed));
    const SequenceErrors e = runSequence(scene, 20, 90, 5);
    std::printf(
        "bent needle (curvature 1.5e-3/px at 480 px), seed %u, frames 20-90: Hough %.2f px (%d missed), "
        "weighted RANSAC %.2f px (%d missed, %d fell back to the line)\n",
        seed, mean(e.hough), e.houghMissed, mean(e.ransac), e.ransacMissed, e.fellBack);
    EXPECT_EQ(e.ransacMissed, 0);
    EXPECT_LT(mean(e.ransac), mean(e.hough)) << "seed " << seed;
    hough.insert(hough.end(), e.hough.begin(), e.hough.end());
    ransac.insert(ransac.end(), e.ransac.begin(), e.ransac.end());
  }
  std::printf("bent needle, all seeds: Hough %.2f px, weighted RANSAC %.2f px\n", mean(hough), mean(ransac));
  EXPECT_LT(mean(ransac), 0.8 * mean(hough));
}

TEST(NeedleWeightedRansac, FollowsABentNeedleFrameToFrameWithThePreviousCurveAsItsBand) {
  // As a tracker runs it: consecutive frames, the previous frame's curve as
  // the band the candidates must stay in (Algorithm 1's Reject_Outliers).
  const eval::NeedleScene scene(sceneOptions(1.5e-3));
  std::vector<double> hough, ransac;
  std::vector<Eigen::Vector2d> shaft;
  for (int f = 30; f <= 70; ++f) {
    const cv::Mat frame = scene.render(f), previous = scene.render(f - 1);
    const eval::NeedleFrameTruth truth = scene.truth(f);
    const NeedleLine kinematic = nominalLine(scene, f);
    const NeedleDetection line = detectNeedleHough(frame, previous, kinematic);
    const NeedleDetection curve = detectNeedleWeightedRansac(frame, previous, kinematic, shaft, line);
    ASSERT_TRUE(line.ok && curve.ok) << "frame " << f;
    hough.push_back((line.tip - truth.tip).norm());
    ransac.push_back((curve.tip - truth.tip).norm());
    shaft = curve.shaft;
  }
  std::printf(
      "bent needle, frames 30-70 in sequence: Hough %.2f px, weighted RANSAC with the previous curve %.2f "
      "px\n",
      mean(hough), mean(ransac));
  EXPECT_LT(mean(ransac), 0.5 * mean(hough));
}

TEST(NeedleWeightedRansac, FallsBackToTheLineWhenATestFails) {
  const eval::NeedleScene scene(sceneOptions(1.5e-3));
  const int f = 45;
  const cv::Mat frame = scene.render(f), previous = scene.render(f - 1);
  const NeedleLine kinematic = nominalLine(scene, f);
  const NeedleDetection hough = detectNeedleHough(frame, previous, kinematic);
  ASSERT_TRUE(hough.ok) << hough.reason;
  const NeedleDetection curve = detectNeedleWeightedRansac(frame, previous, kinematic, {}, hough);
  ASSERT_TRUE(curve.ok);
  EXPECT_FALSE(curve.fellBack) << curve.reason;
  EXPECT_GT(curve.shaft.size(), 2u);

  WeightedRansacOptions strict;
  strict.maxTipDistance = 0.5;  // px: no detection is that close to the nominal kinematics
  const NeedleDetection fallback = detectNeedleWeightedRansac(frame, previous, kinematic, {}, hough, strict);
  EXPECT_TRUE(fallback.ok);
  EXPECT_TRUE(fallback.fellBack);
  EXPECT_EQ(fallback.detector, "ransac");
  EXPECT_NE(fallback.reason.find("tip test"), std::string::npos) << fallback.reason;
  EXPECT_EQ(fallback.tip, hough.tip);
  EXPECT_EQ(fallback.entry, hough.entry);

  strict = {};
  strict.maxAngleDifferenceDeg = 1e-3;
  EXPECT_NE(
      detectNeedleWeightedRansac(frame, previous, kinematic, {}, hough, strict).reason.find("angle test"),
      std::string::npos);

  // A previous needle 60 px away: the band holds tissue, no needle.
  const Eigen::Vector2d shift(0.0, 60.0);
  const NeedleDetection band =
      detectNeedleWeightedRansac(frame, previous, kinematic, {hough.entry + shift, hough.tip + shift}, hough);
  EXPECT_TRUE(band.fellBack) << "tip " << band.tip.transpose();
  EXPECT_EQ(band.tip, hough.tip);

  // With the line missing too, the fallback is no detection.
  const NeedleDetection neither =
      detectNeedleWeightedRansac(frame, previous, kinematic, {}, noDetection("hough", "no line"), strict);
  EXPECT_FALSE(neither.ok);
  EXPECT_TRUE(neither.fellBack);
}

TEST(NeedleWeightedRansac, IsDeterministic) {
  const eval::NeedleScene scene(sceneOptions(1.5e-3));
  const int f = 60;
  const cv::Mat frame = scene.render(f), previous = scene.render(f - 1);
  const NeedleLine kinematic = nominalLine(scene, f);
  const NeedleDetection hough = detectNeedleHough(frame, previous, kinematic);
  const NeedleDetection a = detectNeedleWeightedRansac(frame, previous, kinematic, {}, hough);
  const NeedleDetection b = detectNeedleWeightedRansac(frame, previous, kinematic, {}, hough);
  ASSERT_TRUE(a.ok && b.ok);
  EXPECT_EQ(a.tip, b.tip);
  EXPECT_EQ(a.entry, b.entry);
  EXPECT_EQ(a.shaft.size(), b.shaft.size());
}

TEST(NeedleDetectors, DetectionRecordGivesTheFiltersLineBoxAndShaftDistance) {
  const NeedleDetection d = straightDetection("hough", {40, 30}, {100, 110});
  EXPECT_TRUE(d.ok);
  EXPECT_NEAR(d.line().length, 100.0, 1e-12);
  EXPECT_NEAR(d.angle, std::atan2(80.0, 60.0), 1e-12);
  EXPECT_DOUBLE_EQ(d.box.x0, 40);
  EXPECT_DOUBLE_EQ(d.box.y1, 110);
  // Beyond the tip the shaft goes on as a ray; before the entry it stops.
  EXPECT_NEAR(distanceToShaft(d.shaft, {130, 150}), 0.0, 1e-9);
  EXPECT_NEAR(distanceToShaft(d.shaft, {40, 20}), 10.0, 1e-9);
  EXPECT_NEAR(distanceToShaft(d.shaft, Eigen::Vector2d(70, 70) + 5.0 * Eigen::Vector2d(-0.8, 0.6)), 5.0,
              1e-9);
  const NeedleDetection none = noDetection("ransac", "too dark");
  EXPECT_FALSE(none.ok);
  EXPECT_NE(test::errorOf([&] { none.line(); }, ErrorCode::InvalidArgument).find("too dark"),
            std::string::npos);
}

TEST(NeedleDetectors, RegionIsTheKinematicBoxGrownByTheMargin) {
  NeedleLine line = lineFromSegment({40, 30}, {100, 90});
  const cv::Rect r = detectionRegion(line, cv::Size(240, 240), 20.0);
  EXPECT_EQ(r, cv::Rect(20, 10, 101, 101));
  const cv::Rect clipped = detectionRegion(line, cv::Size(110, 240), 20.0);
  EXPECT_EQ(clipped.x + clipped.width, 110);
}

TEST(NeedleDetectors, BadInputGetsAClearError) {
  const eval::NeedleScene scene(sceneOptions(0.0));
  const cv::Mat frame = scene.render(40);
  const NeedleLine kinematic = nominalLine(scene, 40);
  const NeedleDetection line = detectNeedleHough(frame, cv::Mat(), kinematic);
  using test::errorOf;
  EXPECT_NE(errorOf([&] { detectNeedleHough(cv::Mat(), cv::Mat(), kinematic); }, ErrorCode::InvalidImage)
                .find("empty"),
            std::string::npos);
  cv::Mat asFloat;
  frame.convertTo(asFloat, CV_32F);
  EXPECT_NE(errorOf([&] { detectNeedleHough(asFloat, cv::Mat(), kinematic); }, ErrorCode::InvalidImage)
                .find("CV_8UC1"),
            std::string::npos);
  cv::Mat colour;
  cv::cvtColor(frame, colour, cv::COLOR_GRAY2BGR);
  EXPECT_NE(errorOf([&] { detectNeedleWeightedRansac(colour, cv::Mat(), kinematic, {}, line); },
                    ErrorCode::InvalidImage)
                .find("CV_8UC3"),
            std::string::npos);
  EXPECT_NE(errorOf([&] { detectNeedleHough(frame, frame(cv::Rect(0, 0, 100, 100)), kinematic); },
                    ErrorCode::InvalidImage)
                .find("previous frame is 100x100"),
            std::string::npos);
  NeedleLine outside = kinematic;
  outside.entry += Eigen::Vector2d(1000.0, 0.0);
  EXPECT_NE(errorOf([&] { detectNeedleHough(frame, cv::Mat(), outside); }, ErrorCode::InvalidArgument)
                .find("outside the 240x240 image"),
            std::string::npos);
  errorOf([&] { detectNeedleWeightedRansac(frame, cv::Mat(), outside, {}, line); },
          ErrorCode::InvalidArgument);
  NeedleLine notFinite = kinematic;
  notFinite.angle = std::nan("");
  errorOf([&] { detectNeedleHough(frame, cv::Mat(), notFinite); }, ErrorCode::InvalidArgument);
  HoughOptions badHough;
  badHough.medianKernel = 4;
  EXPECT_NE(
      errorOf([&] { detectNeedleHough(frame, cv::Mat(), kinematic, badHough); }, ErrorCode::InvalidArgument)
          .find("medianKernel"),
      std::string::npos);
  WeightedRansacOptions badRansac;
  badRansac.iterations = 0;
  EXPECT_NE(errorOf([&] { detectNeedleWeightedRansac(frame, cv::Mat(), kinematic, {}, line, badRansac); },
                    ErrorCode::InvalidArgument)
                .find("iterations"),
            std::string::npos);
  errorOf([&] { detectNeedleWeightedRansac(frame, cv::Mat(), kinematic, {Eigen::Vector2d(1, 1)}, line); },
          ErrorCode::InvalidArgument);
}

}  // namespace
}  // namespace strand::tracking::needle
