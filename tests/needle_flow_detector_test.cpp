// The tissue-motion needle detector (tracking/needle/needle_flow_detector.hpp)
// on a generated insertion (eval::NeedleScene, 160x160): the tip near the
// truth while the needle moves, no detection in a pause or without a
// needle, the same answer on cpu, lavapipe and PoCL, and clear errors for
// bad input.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <numbers>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "strand/error.hpp"
#include "strand/eval/synthetic_ultrasound.hpp"
#include "strand/io/convert.hpp"
#include "strand/tracking/needle/kinematics.hpp"
#include "strand/tracking/needle/needle_flow_detector.hpp"
#include "support/test_support.hpp"

namespace strand::tracking::needle {
namespace {

eval::NeedleSceneOptions sceneOptions() {
  eval::NeedleSceneOptions o;
  o.width = 160;
  o.height = 160;
  // 15 fps: the tip moves 1.07 px per frame at 0.1 * 160 px/s, and the last
  // 0.1 s of each 0.6 s pause (1.6-2.2 s) has no motion at all (the drag has
  // relaxed), frames 31-32.
  o.fps = 15.0;
  o.seed = 3;
  return o;
}

Image frameImage(const eval::NeedleScene& scene, int frame) {
  return io::toGrey(scene.render(frame));
}

// What the tracker would hand the detector: the nominal (wrong) calibration
// at the frame's true feedback.
NeedleLine kinematicAt(const eval::NeedleScene& scene, int frame) {
  const double t = frame / scene.options().fps;
  return kinematicLine(scene.nominalParams(), scene.feedbackAt(t), scene.entryRow());
}

// Smooth random texture in [0.1, 0.9] (blobs the flow can follow, plus
// speckle): tissue without a needle.
cv::Mat texture(int w, int h, std::uint32_t seed) {
  cv::RNG rng(seed);
  cv::Mat coarse(h / 4, w / 4, CV_32F), fine(h, w, CV_32F), out;
  rng.fill(coarse, cv::RNG::UNIFORM, 0.0, 1.0);
  rng.fill(fine, cv::RNG::UNIFORM, 0.0, 1.0);
  cv::resize(coarse, out, cv::Size(w, h), 0, 0, cv::INTER_CUBIC);
  cv::GaussianBlur(fine, fine, cv::Size(0, 0), 1.0);
  out = 0.6 * out + 0.4 * fine;
  cv::normalize(out, out, 0.1, 0.9, cv::NORM_MINMAX);
  return out;
}

cv::Mat translated(const cv::Mat& image, double dx, double dy) {
  const cv::Mat m = (cv::Mat_<double>(2, 3) << 1, 0, dx, 0, 1, dy);
  cv::Mat out;
  cv::warpAffine(image, out, m, image.size(), cv::INTER_CUBIC, cv::BORDER_REFLECT_101);
  return out;
}

// A needle line by hand: entry on row 19, 35 degrees, 40 px inserted.
NeedleLine handLine() {
  NeedleLine k;
  k.entry = {40.0, 19.0};
  k.angle = 35.0 * std::numbers::pi / 180.0;
  k.length = 40.0;
  return k;
}

std::unique_ptr<Backend> cpuBackend() {
  std::string why;
  auto backend = test::makeBackend(BackendKind::Cpu, &why);
  EXPECT_TRUE(backend) << why;
  return backend;
}

// The detections of the pairs (f - 1, f) for f in [first, last], one
// detector (so each pair has the previous pair's mask as its prior).
std::vector<NeedleDetection> detectFrames(Backend& backend, const eval::NeedleScene& scene, int first,
                                          int last) {
  FlowNeedleDetector detector(backend);
  std::vector<NeedleDetection> out;
  Image before = frameImage(scene, first - 1);
  for (int f = first; f <= last; ++f) {
    Image now = frameImage(scene, f);
    out.push_back(detector.detect(before, now, kinematicAt(scene, f)));
    before = std::move(now);
  }
  return out;
}

TEST(NeedleFlowDetector, TipNearTheTruthWhileTheNeedleMoves) {
  const eval::NeedleScene scene(sceneOptions());
  auto backend = cpuBackend();
  ASSERT_TRUE(backend);
  // Frames 2-23: the first insertion, 1.07 px per frame; the nominal
  // kinematics are 6-8 px off.
  const int first = 2, last = 23;
  const std::vector<NeedleDetection> d = detectFrames(*backend, scene, first, last);
  int found = 0;
  double sum = 0, worst = 0, kinematicSum = 0;
  for (int f = first; f <= last; ++f) {
    const eval::NeedleFrameTruth truth = scene.truth(f);
    ASSERT_FALSE(truth.paused) << f;
    const NeedleDetection& det = d[static_cast<std::size_t>(f - first)];
    EXPECT_EQ(det.detector, "flow");
    if (!det.ok) {
      EXPECT_FALSE(det.reason.empty()) << f;
      continue;
    }
    ++found;
    const double e = (det.tip - truth.tip).norm();
    sum += e;
    worst = std::max(worst, e);
    kinematicSum += (kinematicAt(scene, f).tip() - truth.tip).norm();
    // The entry on the kinematic entry row, the angle within the limit.
    EXPECT_NEAR(det.entry.y(), scene.entryRow(), 1e-9) << f;
    EXPECT_LE(std::abs(wrapAngle(det.angle - kinematicAt(scene, f).angle)),
              FlowDetectorParams{}.maxAngleDifferenceDeg * std::numbers::pi / 180.0 + 1e-9);
    EXPECT_LE(det.box.x0, det.tip.x());
    EXPECT_GE(det.box.x1, det.tip.x());
  }
  const int pairs = last - first + 1;
  std::printf(
      "flow detector: %d of %d moving pairs found, tip error mean %.2f px, worst %.2f px (kinematics "
      "%.2f px)\n",
      found, pairs, sum / std::max(1, found), worst, kinematicSum / std::max(1, found));
  EXPECT_GE(found, pairs / 2);
  EXPECT_LT(sum / found, 4.0);
  EXPECT_LT(worst, 6.0);
  // Better than the wrong nominal kinematics it started from.
  EXPECT_LT(sum, kinematicSum);
}

TEST(NeedleFlowDetector, NoDetectionInAPause) {
  const eval::NeedleScene scene(sceneOptions());
  auto backend = cpuBackend();
  ASSERT_TRUE(backend);
  // 1.8-2.13 s: the needle stands still and the dragged tissue has relaxed
  // (pairs 27-32, all inside the pause).
  const std::vector<NeedleDetection> d = detectFrames(*backend, scene, 27, 32);
  for (std::size_t i = 0; i < d.size(); ++i) {
    ASSERT_TRUE(scene.truth(27 + static_cast<int>(i)).paused);
    EXPECT_FALSE(d[i].ok) << "pair " << 27 + i << " tip " << d[i].tip.transpose();
    EXPECT_FALSE(d[i].reason.empty());
  }
}

TEST(NeedleFlowDetector, NoDetectionWithoutANeedleWhileTheProbeMoves) {
  auto backend = cpuBackend();
  ASSERT_TRUE(backend);
  const cv::Mat tissue = texture(160, 160, 11);
  FlowNeedleDetector detector(*backend);
  // The whole image moves with the probe: the affine removal leaves nothing.
  const NeedleDetection d =
      detector.detect(io::toGrey(tissue), io::toGrey(translated(tissue, 1.4, -0.8)), handLine());
  EXPECT_FALSE(d.ok);
  EXPECT_EQ(d.detector, "flow");
  EXPECT_NE(d.reason.find("no moving region"), std::string::npos) << d.reason;
}

TEST(NeedleFlowDetector, MotionFarFromTheKinematicNeedleIsNotTheNeedle) {
  auto backend = cpuBackend();
  ASSERT_TRUE(backend);
  // A disc of tissue (radius 8 px, 46 px from the kinematic shaft) moves
  // 2 px along the insertion direction, like a pulsing vessel.
  const cv::Mat tissue = texture(160, 160, 12);
  const NeedleLine k = handLine();
  const Eigen::Vector2d step = 2.0 * k.direction();
  const cv::Mat shifted = translated(tissue, step.x(), step.y());
  cv::Mat moved = tissue.clone();
  cv::Mat disc = cv::Mat::zeros(tissue.size(), CV_8U);
  cv::circle(disc, cv::Point(130, 25), 8, cv::Scalar(255), cv::FILLED);
  shifted.copyTo(moved, disc);
  FlowNeedleDetector detector(*backend);
  const NeedleDetection d = detector.detect(io::toGrey(tissue), io::toGrey(moved), k);
  EXPECT_FALSE(d.ok);
  EXPECT_GE(detector.trace().regions, 1u) << "the disc should be segmented as moving";
  EXPECT_NE(d.reason.find("within"), std::string::npos) << d.reason;
  // The same motion on the kinematic shaft is found.
  cv::Mat onShaft = tissue.clone();
  disc.setTo(0);
  const Eigen::Vector2d mid = k.entry + 0.6 * k.length * k.direction();
  cv::ellipse(disc, cv::Point2d(mid.x(), mid.y()), cv::Size(14, 4), 35.0, 0, 360, cv::Scalar(255),
              cv::FILLED);
  shifted.copyTo(onShaft, disc);
  detector.reset();
  const NeedleDetection found = detector.detect(io::toGrey(tissue), io::toGrey(onShaft), k);
  ASSERT_TRUE(found.ok) << found.reason;
  EXPECT_LT(std::abs(wrapAngle(found.angle - k.angle)), 10.0 * std::numbers::pi / 180.0);
  // The tip where the ellipse ends along the axis: 14 px from its centre.
  EXPECT_LT((found.tip - (mid + 14.0 * k.direction())).norm(), 3.0) << found.tip.transpose();
}

TEST(NeedleFlowDetector, TissueMovingBackwardsIsNotTheNeedle) {
  auto backend = cpuBackend();
  ASSERT_TRUE(backend);
  // A band on the kinematic shaft moves 2 px against the insertion, as the
  // dragged tissue does when it relaxes after the needle stops.
  const cv::Mat tissue = texture(160, 160, 13);
  const NeedleLine k = handLine();
  const Eigen::Vector2d back = -2.0 * k.direction();
  const cv::Mat shifted = translated(tissue, back.x(), back.y());
  cv::Mat moved = tissue.clone(), band = cv::Mat::zeros(tissue.size(), CV_8U);
  const Eigen::Vector2d mid = k.entry + 0.6 * k.length * k.direction();
  cv::ellipse(band, cv::Point2d(mid.x(), mid.y()), cv::Size(14, 4), 35.0, 0, 360, cv::Scalar(255),
              cv::FILLED);
  shifted.copyTo(moved, band);
  FlowNeedleDetector detector(*backend);
  const NeedleDetection d = detector.detect(io::toGrey(tissue), io::toGrey(moved), k);
  EXPECT_FALSE(d.ok);
  EXPECT_NE(d.reason.find("against the insertion"), std::string::npos) << d.reason;
  // Without the check the band is taken for the needle.
  FlowDetectorParams p;
  p.requireForwardMotion = false;
  FlowNeedleDetector lenient(*backend, p);
  EXPECT_TRUE(lenient.detect(io::toGrey(tissue), io::toGrey(moved), k).ok);
}

TEST(NeedleFlowDetector, AgreesAcrossBackends) {
  const eval::NeedleScene scene(sceneOptions());
  const int first = 18, last = 21;
  std::map<BackendKind, std::vector<NeedleDetection>> results;
  for (BackendKind kind : test::availableBackends()) {
    std::string why;
    auto backend = test::makeBackend(kind, &why);
    ASSERT_TRUE(backend) << toString(kind) << ": " << why;
    results[kind] = detectFrames(*backend, scene, first, last);
  }
  const std::vector<NeedleDetection>& cpu = results.at(BackendKind::Cpu);
  int cpuFound = 0;
  for (const NeedleDetection& d : cpu) cpuFound += d.ok ? 1 : 0;
  EXPECT_GE(cpuFound, 3);
  for (const auto& [kind, dets] : results) {
    for (std::size_t i = 0; i < dets.size(); ++i) {
      SCOPED_TRACE(std::string(toString(kind)) + " pair " + std::to_string(first + static_cast<int>(i)));
      ASSERT_EQ(dets[i].ok, cpu[i].ok) << dets[i].reason << " vs cpu " << cpu[i].reason;
      if (!cpu[i].ok) continue;
      const double tipDiff = (dets[i].tip - cpu[i].tip).norm();
      if (kind != BackendKind::Cpu)
        std::printf("%s pair %d: tip differs from cpu by %.3f px, angle by %.3f deg\n", toString(kind),
                    first + static_cast<int>(i), tipDiff,
                    std::abs(wrapAngle(dets[i].angle - cpu[i].angle)) * 180.0 / std::numbers::pi);
      EXPECT_LT(tipDiff, 1.5);
      EXPECT_LT(std::abs(wrapAngle(dets[i].angle - cpu[i].angle)), 3.0 * std::numbers::pi / 180.0);
    }
  }
}

TEST(NeedleFlowDetector, BadInputIsAClearError) {
  auto backend = cpuBackend();
  ASSERT_TRUE(backend);
  FlowNeedleDetector detector(*backend);
  const Image a(160, 160, 1, 0.5f), b(128, 96, 1, 0.5f), colour(160, 160, 3, 0.5f);
  std::string m = test::errorOf([&] { detector.detect(a, b, handLine()); }, ErrorCode::InvalidImage);
  EXPECT_NE(m.find("frames differ in size: 160x160 vs 128x96"), std::string::npos) << m;
  m = test::errorOf([&] { detector.detect(Image(), a, handLine()); }, ErrorCode::InvalidImage);
  EXPECT_NE(m.find("previous frame"), std::string::npos) << m;
  EXPECT_NE(m.find("empty"), std::string::npos) << m;
  m = test::errorOf([&] { detector.detect(a, colour, handLine()); }, ErrorCode::InvalidImage);
  EXPECT_NE(m.find("channel"), std::string::npos) << m;
  m = test::errorOf([&] { detector.detectFromFlow(a, handLine()); }, ErrorCode::InvalidImage);
  EXPECT_NE(m.find("2 channels"), std::string::npos) << m;
  NeedleLine bad = handLine();
  bad.angle = std::nan("");
  m = test::errorOf([&] { detector.detect(a, a, bad); }, ErrorCode::InvalidArgument);
  EXPECT_NE(m.find("kinematic"), std::string::npos) << m;
  // A sequence keeps its size: the prior mask is 160x160 now.
  detector.detectFromFlow(Image(160, 160, 2, 0.0f), handLine());
  m = test::errorOf([&] { detector.detectFromFlow(Image(128, 96, 2, 0.0f), handLine()); },
                    ErrorCode::InvalidImage);
  EXPECT_NE(m.find("size changed from 160x160 to 128x96"), std::string::npos) << m;
  detector.reset();
  EXPECT_FALSE(detector.detectFromFlow(Image(128, 96, 2, 0.0f), handLine()).ok);
  FlowDetectorParams p;
  p.searchRadiusPx = 0;
  m = test::errorOf([&] { FlowNeedleDetector{*backend, p}; }, ErrorCode::InvalidArgument);
  EXPECT_NE(m.find("searchRadiusPx"), std::string::npos) << m;
  p = {};
  p.segmentation.lambda = -1;
  EXPECT_THROW(FlowNeedleDetector(*backend, p), Error);
}

}  // namespace
}  // namespace strand::tracking::needle
