// The offline calibration of the needle kinematics
// (tracking/needle/offline_calibration.hpp) on the ultrasound generator's
// sequences: the fitted parameters put the forward map's tips at least twice
// as close to the truth as the nominal (wrong) calibration did, with a
// nominal calibration as the search region and, at 160x160 on two seeds,
// without one (the insertion search); a tissue sequence without a needle
// refused; the feedback
// interpolation at frame times; the refusals.
#include <gtest/gtest.h>

#include <cstdint>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <cstdio>
#include <initializer_list>
#include <optional>
#include <string>
#include <vector>

#include "strand/error.hpp"
#include "strand/eval/synthetic_ultrasound.hpp"
#include "strand/tracking/needle/feedback_interpolation.hpp"
#include "strand/tracking/needle/offline_calibration.hpp"
#include "support/test_support.hpp"

namespace strand::tracking::needle {
namespace {

eval::NeedleSceneOptions sceneOptions() {
  eval::NeedleSceneOptions o;
  // The detectors' tip errors (several px) must be well below the nominal
  // calibration's (which scales with the image) for the fit to halve it.
  o.width = 400;
  o.height = 300;
  o.fps = 10.0;
  o.seed = 4;
  return o;
}

constexpr int kFrames = 60;

// f throws a strand::Error of `code` whose message holds every one of `parts`.
template <class F>
void expectError(F&& f, ErrorCode code, std::initializer_list<const char*> parts) {
  const std::string message = test::errorOf(f, code);
  for (const char* part : parts) EXPECT_NE(message.find(part), std::string::npos) << message;
}

// Mean distance (px) between the forward map of `p` on the true feedback
// and the truth tip, over the frames whose tip is in the tissue.
double meanTipError(const eval::NeedleScene& scene, const KinematicParams& p, int frames = kFrames) {
  double sum = 0;
  int n = 0;
  for (int f = 0; f < frames; ++f) {
    const eval::NeedleFrameTruth t = scene.truth(f);
    if (!t.tipVisible) continue;
    sum += (forwardKinematics(p, t.feedback) - t.tip).norm();
    ++n;
  }
  return sum / n;
}

OfflineCalibrationResult calibrate(const eval::NeedleScene& scene, std::optional<KinematicParams> nominal,
                                   const OfflineCalibrationOptions& options = {}, int frames = kFrames) {
  const double duration = (frames - 1) / scene.options().fps + 0.1;
  OfflineKinematicCalibrator calibrator(scene.feedbackStream(duration), nominal, std::nullopt, options);
  for (int f = 0; f < frames; ++f) calibrator.addFrame(f, scene.truth(f).t, scene.render(f));
  return calibrator.finish();
}

void expectHalvesTheNominalTipError(const eval::NeedleScene& scene, const OfflineCalibrationResult& r,
                                    const char* what) {
  const double before = meanTipError(scene, scene.nominalParams());
  const double after = meanTipError(scene, r.fit.params);
  std::printf(
      "%s: %d frames, %d detected, %d used, %d inliers, residual %.2f px RMS (median %.2f); mean tip error "
      "vs truth: nominal %.2f px -> calibrated %.2f px\n",
      what, r.framesRead, r.detected, r.used, r.fit.inliers, r.fit.rmsInlier, r.fit.medianResidual, before,
      after);
  EXPECT_GE(r.used, 20);
  EXPECT_LE(after, 0.5 * before);
}

TEST(NeedleOfflineCalibration, EntryRowIsTheSkinLine) {
  const eval::NeedleScene scene(sceneOptions());
  EXPECT_NEAR(estimateEntryRow(scene.render(10)), scene.entryRow(), 1.0);
}

TEST(NeedleOfflineCalibration, HalvesTheNominalTipErrorWithHough) {
  const eval::NeedleScene scene(sceneOptions());
  const OfflineCalibrationResult r = calibrate(scene, scene.nominalParams());
  EXPECT_TRUE(r.fromNominal);
  EXPECT_EQ(r.framesRead, kFrames);
  EXPECT_EQ(r.framesInTime, kFrames);
  EXPECT_LT(r.fit.rmsInlier, r.initialRms);
  expectHalvesTheNominalTipError(scene, r, "hough, nominal region");
}

TEST(NeedleOfflineCalibration, HalvesTheNominalTipErrorWithRansac) {
  const eval::NeedleScene scene(sceneOptions());
  OfflineCalibrationOptions options;
  options.detector = CalibrationDetector::Ransac;
  const OfflineCalibrationResult r = calibrate(scene, scene.nominalParams(), options);
  expectHalvesTheNominalTipError(scene, r, "ransac, nominal region");
}

// Without a nominal calibration, on small sequences of two seeds: the
// insertion search's tips, then the fit.
TEST(NeedleOfflineCalibration, HalvesTheNominalTipErrorWithoutANominalCalibration) {
  constexpr int kSmallFrames = 60;
  for (const std::uint32_t seed : {2u, 5u}) {
    eval::NeedleSceneOptions o;
    o.width = o.height = 160;
    o.fps = 10.0;
    o.seed = seed;
    const eval::NeedleScene scene(o);
    const OfflineCalibrationResult r = calibrate(scene, std::nullopt, {}, kSmallFrames);
    EXPECT_FALSE(r.fromNominal);
    const double before = meanTipError(scene, scene.nominalParams(), kSmallFrames);
    const double after = meanTipError(scene, r.fit.params, kSmallFrames);
    std::printf(
        "search, seed %u, 160x160: %d frames, %d found, %d used, %d inliers, residual %.2f px RMS (median "
        "%.2f); mean tip error vs truth: nominal %.2f px -> calibrated %.2f px\n",
        seed, r.framesRead, r.detected, r.used, r.fit.inliers, r.fit.rmsInlier, r.fit.medianResidual, before,
        after);
    EXPECT_GE(r.used, kSmallFrames / 2);
    EXPECT_LE(after, 0.5 * before) << "seed " << seed;
  }
}

// Layered tissue with fresh speckle each frame, drifting down with the
// probe, and no needle: the search finds no line that advances with the
// feedback length.
TEST(NeedleOfflineCalibration, RefusesATissueSequenceWithoutANeedle) {
  const eval::NeedleScene scene(sceneOptions());
  const std::vector<FeedbackSample> stream = scene.feedbackStream(4.0);
  cv::Mat layers(160, 160, CV_8UC1);
  for (int r = 0; r < layers.rows; ++r) layers.row(r).setTo(r < 20 ? 10 : 60 + 40 * ((r / 17) % 3));
  OfflineKinematicCalibrator calibrator(stream, std::nullopt, std::nullopt);
  cv::RNG rng(7);
  for (int f = 0; f < 40; ++f) {
    cv::Mat frame, speckle(layers.size(), CV_8UC1);
    const cv::Mat shift = (cv::Mat_<double>(2, 3) << 1, 0, 0, 0, 1, 0.1 * f);
    cv::warpAffine(layers, frame, shift, layers.size(), cv::INTER_LINEAR, cv::BORDER_REPLICATE);
    rng.fill(speckle, cv::RNG::NORMAL, 0, 12);
    frame += speckle;
    calibrator.addFrame(f, 0.1 * f, frame);
  }
  expectError([&] { (void)calibrator.finish(); }, ErrorCode::InvalidArgument,
              {"too few usable detections", "no needle found"});
}

TEST(NeedleKinematicCalibration, FreeParametersMoveAndTheOthersHold) {
  const eval::NeedleScene scene(sceneOptions());
  const KinematicParams truth = scene.trueParams();
  std::vector<CalibrationSample> samples;
  for (int f = 0; f < kFrames; f += 3) {
    const ActuatorFeedback fb = scene.truth(f).feedback;
    samples.push_back({fb, forwardKinematics(truth, fb)});
  }
  KinematicParams start = truth;
  start.x_off += 6.0;
  start.y_off -= 4.0;
  start.p_theta = 1.0;  // wrong, and held
  CalibrationOptions options;
  options.free = {false, false, false, false, false, false, true, true};  // x_off, y_off
  const KinematicCalibration fit = calibrateKinematics(samples, start, options);
  EXPECT_EQ(fit.params.p_theta, 1.0);
  EXPECT_EQ(fit.params.l_off, truth.l_off);
  EXPECT_LT(std::abs(fit.params.x_off - truth.x_off), 6.0);
  EXPECT_GT(fit.medianResidual, 0.1);  // p_theta held wrong: the tips cannot all fit
  options.free = {true, true, false, false, true, true, false, false};
  expectError([&] { (void)calibrateKinematics(samples, start, options); }, ErrorCode::InvalidArgument,
              {"gauge"});
  options.free = {};
  expectError([&] { (void)calibrateKinematics(samples, start, options); }, ErrorCode::InvalidArgument,
              {"no parameter"});
}

TEST(NeedleFeedbackInterpolation, IsLinearBetweenSamplesAndEmptyOutsideTheStream) {
  const std::vector<FeedbackSample> stream{
      {0.0, 0.01, {10.0, 30.0}}, {0.1, 0.11, {12.0, 31.0}}, {0.2, 0.21, {12.0, 33.0}}};
  const auto mid = feedbackAtTime(stream, 0.025);
  ASSERT_TRUE(mid.has_value());
  EXPECT_NEAR(mid->length_mm, 10.5, 1e-12);
  EXPECT_NEAR(mid->angle_deg, 30.25, 1e-12);
  const auto late = feedbackAtTime(stream, 0.15);
  ASSERT_TRUE(late.has_value());
  EXPECT_NEAR(late->angle_deg, 32.0, 1e-12);
  EXPECT_NEAR(feedbackAtTime(stream, 0.0)->length_mm, 10.0, 1e-12);
  EXPECT_NEAR(feedbackAtTime(stream, 0.2)->angle_deg, 33.0, 1e-12);
  EXPECT_FALSE(feedbackAtTime(stream, -0.001).has_value());
  EXPECT_FALSE(feedbackAtTime(stream, 0.2001).has_value());
  EXPECT_FALSE(feedbackAtTime({}, 0.0).has_value());
}

TEST(NeedleOfflineCalibration, RefusesFramesOfDifferentSizesAndTooFewDetections) {
  const eval::NeedleScene scene(sceneOptions());
  const std::vector<FeedbackSample> stream = scene.feedbackStream(1.0);
  OfflineKinematicCalibrator sizes(stream, scene.nominalParams(), std::nullopt);
  sizes.addFrame(0, 0.0, scene.render(0));
  expectError([&] { sizes.addFrame(1, 0.1, cv::Mat(100, 100, CV_8UC1, cv::Scalar(0))); },
              ErrorCode::InvalidImage, {"different sizes", "100x100", "400x300"});

  // Blank frames: nothing to detect.
  OfflineKinematicCalibrator blank(stream, scene.nominalParams(), std::nullopt);
  for (int f = 0; f < 10; ++f) blank.addFrame(f, 0.1 * f, cv::Mat(300, 400, CV_8UC1, cv::Scalar(60)));
  expectError([&] { (void)blank.finish(); }, ErrorCode::InvalidArgument,
              {"too few usable detections", "0 of 10 frames"});

  // Frames after the stream ends.
  OfflineKinematicCalibrator late(stream, scene.nominalParams(), std::nullopt);
  for (int f = 0; f < 3; ++f) late.addFrame(f, 5.0 + f, scene.render(f));
  expectError([&] { (void)late.finish(); }, ErrorCode::InvalidArgument, {"does not overlap"});
}

}  // namespace
}  // namespace strand::tracking::needle
