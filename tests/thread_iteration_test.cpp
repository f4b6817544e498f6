// The thread tracker's curve iteration (tracking/thread_iteration.hpp,
// Jackson 2016 section 3.6): from a perturbed or previous-frame curve, on the
// generator's stereo scenes segmented on the cpu backend, the curve moves
// onto the thread of the frame; the energy drops; the stopping rule stops;
// a frame without a thread gives a bad residual.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <functional>
#include <string>
#include <vector>

#include "strand/device.hpp"
#include "strand/error.hpp"
#include "strand/eval/synthetic_thread.hpp"
#include "strand/io/convert.hpp"
#include "strand/segmentation.hpp"
#include "strand/tracking/thread_ends.hpp"
#include "strand/tracking/thread_energy.hpp"
#include "strand/tracking/thread_fit.hpp"
#include "strand/tracking/thread_iteration.hpp"

namespace strand::tracking {
namespace {

ErrorCode codeOf(const std::function<void()>& f, std::string* message = nullptr) {
  try {
    f();
  } catch (const Error& e) {
    if (message) *message = e.what();
    return e.code();
  }
  ADD_FAILURE() << "no strand::Error thrown";
  return ErrorCode::Internal;
}

struct Fields {
  Image left, right;  // V' (2 channels)
};

Fields segmentPair(const eval::StereoPicture& pair) {
  DeviceRequest r;
  r.backend = "cpu";
  auto backend = createBackend(r);
  FrangiParams frangi;
  frangi.sigmas = {1.0f, 1.5f};
  frangi.cAuto = true;
  frangi.polarity = Polarity::Dark;  // the thread is darker than the tissue
  return {segment(*backend, io::toGrey(pair.left), frangi).direction,
          segment(*backend, io::toGrey(pair.right), frangi).direction};
}

eval::ThreadSceneOptions sceneOptions() {
  eval::ThreadSceneOptions o;
  o.width = 320;
  o.height = 240;
  o.diameterMm = 1.5;
  return o;
}

// Eq. 3.21-3.23 on dense samples: from every 0.5 mm of the truth to the
// nearest of 4000 samples of the curve, RMS and maximum (mm).
struct Distance {
  double rms = 0.0, max = 0.0;
};
Distance distanceToTruth(const ThreadCurve& curve, const ThreadCurve& truth) {
  const Eigen::Matrix3Xd c = curve.points(curve.evenlySpacedParameters(4000));
  const Eigen::Matrix3Xd t = truth.pointsEvery(0.5);
  Distance d;
  for (Eigen::Index i = 0; i < t.cols(); ++i) {
    const double e = std::sqrt((c.colwise() - t.col(i)).colwise().squaredNorm().minCoeff());
    d.rms += e * e;
    d.max = std::max(d.max, e);
  }
  d.rms = std::sqrt(d.rms / static_cast<double>(t.cols()));
  return d;
}

// The truth with a smooth offset of about `mm` on every control point
// (x, y and depth), the ends included.
ThreadCurve perturbed(const ThreadCurve& truth, double mm) {
  Eigen::Matrix3Xd c = truth.controlPoints();
  for (Eigen::Index i = 0; i < c.cols(); ++i) {
    const double s = static_cast<double>(i);
    c.col(i) += mm * Eigen::Vector3d(std::sin(0.9 * s), std::cos(0.7 * s), 0.5 * std::sin(0.5 * s + 1.0));
  }
  const ThreadCurve moved(c, truth.knots());
  // As the initialisation would give it: one control point per 8 mm.
  return fitThreadCurve(moved.pointsEvery(1.0), static_cast<int>(std::lround(moved.length() / 8.0))).curve;
}

// A horizontal ridge y = 20 on x in [0, 40], Gaussian across, with v1's sign
// flipping from pixel to pixel (as an eigenvector's may).
Image horizontalRidge() {
  Image v(64, 40, 2, 0.0f);
  for (int y = 0; y < 40; ++y)
    for (int x = 0; x <= 40; ++x) {
      const float m = std::exp(-0.5f * static_cast<float>((y - 20) * (y - 20)) / 2.0f);
      v.at(x, y, 0) = ((x + y) % 2 ? -1.0f : 1.0f) * m;
    }
  return v;
}

TEST(ThreadEnergy, PointEnergyAndForcesOnAStraightRidge) {
  const Image image = horizontalRidge();
  const RidgeField field(image);
  const Eigen::Vector2d along(1, 0), across(0, 1);
  // Eq. 3.5: -|V| cos^2, whatever the sign of v1.
  EXPECT_NEAR(pointEnergy(field, {10.5, 20}, along), -1.0, 1e-6);
  EXPECT_NEAR(pointEnergy(field, {10.5, 20}, across), 0.0, 1e-6);
  EXPECT_NEAR(pointEnergy(field, {10, 21}, along), -std::exp(-0.25), 1e-6);
  // Eq. 3.6-3.7, 3.10: towards the ridge, across the tangent only.
  ForceOptions o;
  o.gain = 1.0;
  const Eigen::Vector2d f = normalForce(field, {10, 21.2}, along, o);
  EXPECT_NEAR(f.x(), 0.0, 1e-12);
  EXPECT_LT(f.y(), -0.6);
  EXPECT_GT(f.y(), -1.6);
  EXPECT_NEAR(normalForce(field, {10, 20}, along, o).norm(), 0.0, 1e-9);
  // Off the ridge's reach (|V| = 0 around it): nothing to descend.
  EXPECT_NEAR(normalForce(field, {10, 35}, along, o).norm(), 0.0, 1e-12);
  // Eq. 3.8-3.9, 3.11: the end is pulled along the tangent to where |V|
  // falls to V_cl (x = 40 .. 41 here), from either side, by at most maxStepPx.
  o.endGain = 1.0;
  const Eigen::Vector2d grow = endForce(field, {39, 20}, along, 0.5, o);
  EXPECT_NEAR(grow.y(), 0.0, 1e-12);
  EXPECT_GT(grow.x(), 1.0);
  EXPECT_LE(grow.x(), 2.0);
  const Eigen::Vector2d shrink = endForce(field, {42, 20}, along, 0.5, o);
  EXPECT_LT(shrink.x(), -1.0);
  EXPECT_GE(shrink.x(), -2.0);
  EXPECT_GT(endEnergy(field, {42, 20}, along, 0.5), endEnergy(field, {40.5, 20}, along, 0.5));
  // The residual's ridge centre: 1.2 px below.
  const auto offset = ridgeOffset(field, {10, 18.8}, along, 4.0, 0.5);
  ASSERT_TRUE(offset.has_value());
  EXPECT_NEAR(*offset, 1.2, 0.1);
  EXPECT_FALSE(ridgeOffset(field, {10, 32}, along, 4.0, 0.5).has_value());
  const Image one(8, 8, 1);
  EXPECT_THROW(RidgeField{one}, Error);
}

TEST(ThreadIteration, PatternFromAPerturbedCurve) {
  const eval::ThreadScene scene(eval::ThreadCase::Pattern, sceneOptions());
  const Fields f = segmentPair(scene.render(0));
  const ThreadCurve truth = scene.threads(0).at(0);
  const ThreadCurve start = perturbed(truth, 1.2);
  const Distance before = distanceToTruth(start, truth);
  const ThreadIterationResult r = iterate(start, f.left, f.right, scene.rig());
  const Distance after = distanceToTruth(r.curve, truth);
  const double lengthError = std::abs(r.curve.length() - truth.length()) / truth.length();
  const double energy = r.energy;
  std::printf(
      "pattern 320x240 from +-1.2 mm: RMS %.3f -> %.3f mm, max %.3f -> %.3f mm, length %.2f mm (truth %.2f, "
      "error %.2f %%), %d iterations (converged %d, last move %.4f mm), residual L %.3f px (ridge %.2f) R "
      "%.3f px "
      "(ridge %.2f), energy %.4f -> %.4f, %d control points\n",
      before.rms, after.rms, before.max, after.max, r.curve.length(), truth.length(), 100 * lengthError,
      r.iterations, r.converged, r.lastMoveMm, r.views[0].rmsPx, r.views[0].ridgeFraction, r.views[1].rmsPx,
      r.views[1].ridgeFraction, r.startEnergy, energy, r.curve.controlCount());
  // Measured at 320x240 (1.5 mm thread, 2.6 px): RMS 0.37 mm, max 0.73 mm,
  // length error 0.01 %, 13 iterations. One pixel of disparity is 4.8 mm
  // of depth here, so these are about 0.1 px in the images; the bounds are
  // the targets (RMS 0.5 mm, max 1.5 mm, length 1 %).
  EXPECT_LT(after.rms, 0.5);
  EXPECT_LT(after.max, 1.5);
  EXPECT_LT(lengthError, 0.01);
  EXPECT_LT(after.rms, 0.5 * before.rms);
  EXPECT_LT(energy, r.startEnergy);
  EXPECT_TRUE(r.converged);
  EXPECT_LT(r.iterations, ThreadIterationOptions{}.maxIterations);
}

TEST(ThreadIteration, PatternAtTheTilts) {
  // Table 3.2's tilts, from the same kind of perturbed start.
  for (eval::ThreadCase c : {eval::ThreadCase::PatternPlus15X, eval::ThreadCase::PatternMinus15X,
                             eval::ThreadCase::PatternPlus15Y, eval::ThreadCase::PatternMinus15Y}) {
    const eval::ThreadScene scene(c, sceneOptions());
    const Fields f = segmentPair(scene.render(0));
    const ThreadCurve truth = scene.threads(0).at(0);
    const ThreadCurve start = perturbed(truth, 1.2);
    const ThreadIterationResult r = iterate(start, f.left, f.right, scene.rig());
    const Distance before = distanceToTruth(start, truth), after = distanceToTruth(r.curve, truth);
    const double lengthError = std::abs(r.curve.length() - truth.length()) / truth.length();
    std::printf("%s 320x240: RMS %.3f -> %.3f mm, max %.3f -> %.3f mm, length error %.2f %%, %d iterations\n",
                eval::toString(c), before.rms, after.rms, before.max, after.max, 100 * lengthError,
                r.iterations);
    // Measured: RMS 0.38-0.40 mm, max 0.75-1.24 mm, length 0.07-0.51 %.
    EXPECT_LT(after.rms, 0.5 * before.rms) << eval::toString(c);
    EXPECT_LT(after.rms, 0.5) << eval::toString(c);
    EXPECT_LT(after.max, 1.5) << eval::toString(c);
    EXPECT_LT(lengthError, 0.01) << eval::toString(c);
  }
}

TEST(ThreadIteration, StoppingRuleStops) {
  const eval::ThreadScene scene(eval::ThreadCase::Pattern, sceneOptions());
  const Fields f = segmentPair(scene.render(0));
  const ThreadCurve start = perturbed(scene.threads(0).at(0), 1.2);
  ThreadIterationOptions o;
  o.maxIterations = 3;
  const ThreadIterationResult capped = iterate(start, f.left, f.right, scene.rig(), o);
  EXPECT_EQ(capped.iterations, 3);
  EXPECT_FALSE(capped.converged);
  EXPECT_GT(capped.lastMoveMm, o.toleranceMm);
  // A loose tolerance stops as soon as the moves fall below it.
  o.maxIterations = 50;
  o.toleranceMm = 0.5;
  o.backtracking = false;
  const ThreadIterationResult loose = iterate(start, f.left, f.right, scene.rig(), o);
  EXPECT_TRUE(loose.converged);
  EXPECT_LT(loose.lastMoveMm, 0.5);
  EXPECT_LT(loose.iterations, 50);
}

TEST(ThreadIteration, TransposeUpdateAlsoConverges) {
  // Eq. 3.17-3.19 as the thesis writes them.
  const eval::ThreadScene scene(eval::ThreadCase::Pattern, sceneOptions());
  const Fields f = segmentPair(scene.render(0));
  const ThreadCurve truth = scene.threads(0).at(0);
  const ThreadCurve start = perturbed(truth, 1.2);
  ThreadIterationOptions o;
  o.update = ControlPointUpdate::Transpose;
  const ThreadIterationResult r = iterate(start, f.left, f.right, scene.rig(), o);
  const Distance before = distanceToTruth(start, truth), after = distanceToTruth(r.curve, truth);
  std::printf(
      "transpose update: RMS %.3f -> %.3f mm, max %.3f -> %.3f mm, length %.2f (truth %.2f), %d iterations\n",
      before.rms, after.rms, before.max, after.max, r.curve.length(), truth.length(), r.iterations);
  EXPECT_LT(after.rms, 0.7 * before.rms);
  EXPECT_LT(r.energy, r.startEnergy);
}

TEST(ThreadIteration, NoThreadGivesABadResidual) {
  const eval::ThreadScene scene(eval::ThreadCase::Pattern, sceneOptions());
  const ThreadCurve truth = scene.threads(0).at(0);
  const ThreadCurve start = perturbed(truth, 1.2);
  const Fields with = segmentPair(scene.render(0));
  const Fields without = segmentPair(scene.render(0, {}));
  const ThreadIterationResult good = iterate(start, with.left, with.right, scene.rig());
  // The tracker keeps V_cl from a frame where it saw the thread.
  ThreadIterationOptions o;
  o.cutoff = good.views[0].cutoff;
  const ThreadIterationResult lost = iterate(start, without.left, without.right, scene.rig(), o);
  std::printf(
      "with thread: residual %.3f / %.3f px, ridge %.2f / %.2f, energy %.4f; without: residual %.3f / %.3f "
      "px, "
      "ridge %.2f / %.2f, energy %.4f, length %.1f mm (start %.1f)\n",
      good.views[0].rmsPx, good.views[1].rmsPx, good.views[0].ridgeFraction, good.views[1].ridgeFraction,
      good.energy, lost.views[0].rmsPx, lost.views[1].rmsPx, lost.views[0].ridgeFraction,
      lost.views[1].ridgeFraction, lost.energy, lost.curve.length(), start.length());
  for (int v = 0; v < 2; ++v) {
    EXPECT_GT(good.views[v].ridgeFraction, 0.9);
    EXPECT_LT(good.views[v].rmsPx, 1.0);
    EXPECT_LT(lost.views[v].ridgeFraction, 0.5);
  }
  EXPECT_GT(lost.energy, 0.5 * good.energy);  // energies are negative: much weaker
}

TEST(ThreadIteration, FollowsThePulledThreadsLength) {
  // A tracker's loop: every 3rd frame (0.97 mm of length change each), from
  // the previous result.
  const eval::ThreadScene scene(eval::ThreadCase::Pulled, sceneOptions());
  ThreadCurve curve = scene.threads(0).at(0);
  double worst = 0.0;
  ThreadIterationOptions o;
  for (int frame = 3; frame <= 30; frame += 3) {
    const Fields f = segmentPair(scene.render(frame));
    const ThreadIterationResult r = iterate(curve, f.left, f.right, scene.rig(), o);
    o.cutoff = 0.5 * (r.views[0].cutoff + r.views[1].cutoff);
    curve = r.curve;
    const ThreadCurve truth = scene.threads(frame).at(0);
    const double error = (curve.length() - truth.length()) / truth.length();
    const Distance d = distanceToTruth(curve, truth);
    std::printf(
        "pulled frame %d: length %.2f mm (truth %.2f, %+.2f %%), RMS %.3f max %.3f mm, %d iterations, %d "
        "control points, residual %.2f / %.2f px\n",
        frame, curve.length(), truth.length(), 100 * error, d.rms, d.max, r.iterations, curve.controlCount(),
        r.views[0].rmsPx, r.views[1].rmsPx);
    worst = std::max(worst, std::abs(error));
  }
  // Measured: within 1.9 % on every frame (the target is 2 %); the
  // shape drifts, RMS 0.14 mm at frame 3 to 1.05 mm at frame 30 (max 1.8)
  // while the image residual stays 0.11-0.16 px: the drift is in depth.
  EXPECT_LT(worst, 0.02);
  EXPECT_LT(distanceToTruth(curve, scene.threads(30).at(0)).rms, 1.5);
}

TEST(ThreadIteration, FollowsTheFigure8FrameToFrame) {
  // Table 3.1's first case: the free end on a figure-8 at 11.3 mm/s, every
  // frame (0.38 mm of end travel) from the previous result, for 2 s.
  const eval::ThreadScene scene(eval::ThreadCase::Figure8, sceneOptions());
  ThreadCurve curve = scene.threads(0).at(0);
  ThreadIterationOptions o;
  double worst = 0.0, worstRms = 0.0, worstResidual = 0.0;
  for (int frame = 1; frame <= 60; ++frame) {
    const Fields f = segmentPair(scene.render(frame));
    const ThreadIterationResult r = iterate(curve, f.left, f.right, scene.rig(), o);
    o.cutoff = 0.5 * (r.views[0].cutoff + r.views[1].cutoff);
    curve = r.curve;
    const ThreadCurve truth = scene.threads(frame).at(0);
    worst = std::max(worst, std::abs(curve.length() - truth.length()) / truth.length());
    worstRms = std::max(worstRms, distanceToTruth(curve, truth).rms);
    worstResidual = std::max({worstResidual, r.views[0].rmsPx, r.views[1].rmsPx});
    if (frame % 15 == 0)
      std::printf("figure8 frame %d: length %.2f mm (truth %.2f), RMS %.3f mm, %d iterations\n", frame,
                  curve.length(), truth.length(), distanceToTruth(curve, truth).rms, r.iterations);
  }
  std::printf("figure8 frames 1-60: worst length error %.2f %%, worst RMS %.3f mm, worst residual %.2f px\n",
              100 * worst, worstRms, worstResidual);
  // Measured: length within 0.79 %, RMS up to 0.98 mm (the depth drifts),
  // residual at most 0.15 px. Beyond frame 76 the fixed end's depth has
  // drifted far enough for it to grow in depth (docs/thread-tracking.md).
  EXPECT_LT(worst, 0.01);
  EXPECT_LT(worstResidual, 0.5);
  EXPECT_LT(worstRms, 1.5);
}

// The thread model as the initialisation would give it: one control point
// per 8 mm of the curve.
ThreadCurve coarse(const ThreadCurve& c) {
  return fitThreadCurve(c.pointsEvery(1.0), std::max(4, static_cast<int>(std::lround(c.length() / 8.0))))
      .curve;
}

TEST(ThreadIteration, ALongStartShrinksToTheThread) {
  // Frame 45 of the pulled thread (54.5 mm) from its own curve continued
  // 30 % beyond the free end and refitted coarsely (71 mm, 9 control
  // points): the free end moves back along the curve, a knot goes.
  const eval::ThreadScene scene(eval::ThreadCase::Pulled, sceneOptions());
  const ThreadCurve truth = scene.threads(45).at(0);
  const ThreadCurve start = coarse(moveEnds(truth, 0.0, 0.3 * truth.length()));
  const Fields f = segmentPair(scene.render(45));
  ThreadIterationOptions o;
  o.maxIterations = 300;  // 16 mm at most maxStepPx a step
  const ThreadIterationResult r = iterate(start, f.left, f.right, scene.rig(), o);
  const double error = (r.curve.length() - truth.length()) / truth.length();
  const Distance d = distanceToTruth(r.curve, truth);
  std::printf(
      "coarse shrink: %.2f mm -> %.2f mm, %d -> %d control points (truth %.2f, %+.2f %%), RMS %.3f max %.3f "
      "mm, "
      "%d iterations\n",
      start.length(), r.curve.length(), start.controlCount(), r.curve.controlCount(), truth.length(),
      100 * error, d.rms, d.max, r.iterations);
  // Measured: 54.24 mm (-0.57 %), 9 -> 8 control points, RMS 0.06 mm, 33 iterations.
  EXPECT_LT(std::abs(error), 0.01);
  EXPECT_LT(d.rms, 0.5);
  EXPECT_LT(r.curve.controlCount(), start.controlCount());
  EXPECT_TRUE(r.converged);
}

TEST(ThreadIteration, BadInputIsRefused) {
  const eval::ThreadScene scene(eval::ThreadCase::Pattern, sceneOptions());
  const ThreadCurve truth = scene.threads(0).at(0);
  const Image two(320, 240, 2, 0.0f), one(320, 240, 1, 0.0f), small(160, 120, 2, 0.0f);
  std::string msg;
  EXPECT_EQ(codeOf([&] { iterate(truth, one, two, scene.rig()); }, &msg), ErrorCode::InvalidArgument);
  EXPECT_NE(msg.find("2-channel"), std::string::npos) << msg;
  EXPECT_EQ(codeOf([&] { iterate(truth, two, small, scene.rig()); }, &msg), ErrorCode::InvalidImage);
  EXPECT_NE(msg.find("right field is 160x120"), std::string::npos) << msg;
  ThreadIterationOptions o;
  o.maxIterations = 0;
  EXPECT_EQ(codeOf([&] { iterate(truth, two, two, scene.rig(), o); }, &msg), ErrorCode::InvalidArgument);
  EXPECT_NE(msg.find("max iterations"), std::string::npos) << msg;
  // Behind the cameras.
  Eigen::Matrix3Xd c = truth.controlPoints();
  c.row(2).array() -= 400.0;
  EXPECT_EQ(codeOf([&] { iterate(ThreadCurve(c, truth.knots()), two, two, scene.rig()); }, &msg),
            ErrorCode::InvalidArgument);
  EXPECT_NE(msg.find("leaves the cameras' view"), std::string::npos) << msg;
}

}  // namespace
}  // namespace strand::tracking
