// The fused needle tracker (tracking/needle/needle_tracker.hpp) under input
// faults (issue 13, trackers under faults): dropped frames, duplicated and
// out-of-order frame times, NaN in a kinematics row, and a kinematics stream
// that stops early. Each is reported in the frame's `faults`, and the tracker
// keeps giving a finite fused estimate; a generated 160x160 insertion at
// 15 fps, the nominal calibration.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "strand/eval/synthetic_ultrasound.hpp"
#include "strand/tracking/needle/needle_tracker.hpp"
#include "support/needle_sequence.hpp"
#include "support/test_support.hpp"

namespace strand {
namespace {

using namespace tracking::needle;

constexpr int kFrames = test::kNeedleFrames;
constexpr double kFps = test::kNeedleFps;
using Sequence = test::NeedleSequence;
const Sequence& sequence() {
  return test::needleSequence();
}

double tipError(const TrackedNeedleFrame& f, int truthFrame) {
  return (f.fusedLine.tip() - sequence().scene.truth(truthFrame).tip).norm();
}

bool hasFault(const TrackedNeedleFrame& f, const char* name) {
  return std::find(f.faults.begin(), f.faults.end(), name) != f.faults.end();
}

// Hough, RANSAC and the kinematics: quick, no backend.
NeedleTrackerOptions lineOptions() {
  NeedleTrackerOptions o;
  o.flow = false;
  o.entryRow = sequence().scene.entryRow();
  return o;
}

TEST(NeedleTrackerFaults, CleanFramesReportNoFault) {
  NeedleTracker tracker(sequence().scene.nominalParams(), sequence().feedback, lineOptions(), nullptr);
  for (int f = 0; f < 10; ++f) EXPECT_TRUE(tracker.process(f, f / kFps, sequence().frames[f]).faults.empty());
  EXPECT_TRUE(tracker.summary().faults.empty());
}

TEST(NeedleTrackerFaults, DroppedFramesAreCountedAndTheFlowPriorIsReset) {
  std::string why;
  auto backend = test::makeBackend(BackendKind::Cpu, &why);
  ASSERT_NE(backend, nullptr) << why;
  NeedleTrackerOptions o = lineOptions();
  o.flow = true;
  NeedleTracker tracker(sequence().scene.nominalParams(), sequence().feedback, o, backend.get());
  std::vector<TrackedNeedleFrame> out;
  // Frames 13-15 are missing (a frame-number gap); frame 25 arrives with the
  // number 22 but at frame 25's time (a time gap of three frames, numbers in a row).
  for (int f = 0; f < 13; ++f) out.push_back(tracker.process(f, f / kFps, sequence().frames[f]));
  for (int f = 16; f < 22; ++f) out.push_back(tracker.process(f, f / kFps, sequence().frames[f]));
  const TrackedNeedleFrame gap = out[13], timeGap = tracker.process(22, 25 / kFps, sequence().frames[25]);
  EXPECT_TRUE(hasFault(gap, needle_fault::kFramesDropped));
  EXPECT_EQ(gap.droppedBefore, 3);
  EXPECT_TRUE(hasFault(timeGap, needle_fault::kFramesDropped));
  EXPECT_EQ(timeGap.droppedBefore, 3);
  for (std::size_t i = 0; i < out.size(); ++i) {
    if (i == 13) continue;
    EXPECT_TRUE(out[i].faults.empty()) << "frame " << out[i].frame;
  }
  const NeedleTrackerSummary s = tracker.summary();
  EXPECT_EQ(s.droppedFrames, 6);
  EXPECT_EQ(s.faults.at(needle_fault::kFramesDropped), 2);
  // Still tracking across the gaps.
  ASSERT_TRUE(gap.ok && timeGap.ok);
  std::printf("fused tip error after the gaps: %.2f px (frame 16), %.2f px (frame 25)\n", tipError(gap, 16),
              tipError(timeGap, 25));
  EXPECT_LT(tipError(gap, 16), 8.0);
  EXPECT_LT(tipError(timeGap, 25), 8.0);
}

TEST(NeedleTrackerFaults, DuplicatedOutOfOrderAndNonFiniteTimesAreSkipped) {
  NeedleTracker tracker(sequence().scene.nominalParams(), sequence().feedback, lineOptions(), nullptr);
  std::vector<TrackedNeedleFrame> out;
  for (int f = 0; f < 12; ++f) out.push_back(tracker.process(f, f / kFps, sequence().frames[f]));
  const std::size_t appliedBefore = tracker.summary().applied;
  const TrackedNeedleFrame duplicated = tracker.process(12, 11 / kFps, sequence().frames[12]);
  const TrackedNeedleFrame back = tracker.process(13, 9 / kFps, sequence().frames[13]);
  const TrackedNeedleFrame nan =
      tracker.process(14, std::numeric_limits<double>::quiet_NaN(), sequence().frames[14]);
  EXPECT_EQ(duplicated.faults, std::vector<std::string>{needle_fault::kTimeDuplicated});
  EXPECT_EQ(back.faults, std::vector<std::string>{needle_fault::kTimeOutOfOrder});
  EXPECT_EQ(nan.faults, std::vector<std::string>{needle_fault::kTimeNotFinite});
  // Not processed: no detector ran, nothing reached the filter.
  EXPECT_TRUE(duplicated.sources.empty() && back.sources.empty() && nan.sources.empty());
  EXPECT_EQ(tracker.summary().applied, appliedBefore);
  // The estimate at the frame's time: the previous frame's for a repeat or NaN, an earlier one for a step
  // back.
  ASSERT_TRUE(duplicated.ok && back.ok && nan.ok);
  EXPECT_LT((duplicated.fusedLine.tip() - out[11].fusedLine.tip()).norm(), 1e-9);
  EXPECT_DOUBLE_EQ(nan.t, 11 / kFps);
  EXPECT_LT((nan.fusedLine.tip() - out[11].fusedLine.tip()).norm(), 1e-9);
  EXPECT_LT((back.fusedLine.tip() - out[9].fusedLine.tip()).norm(), 0.5);
  // Then the stream goes on as if the faulty frames were not there.
  const TrackedNeedleFrame next = tracker.process(15, 12 / kFps, sequence().frames[12]);
  EXPECT_TRUE(next.faults.empty());
  EXPECT_FALSE(next.sources.empty());
  const NeedleTrackerSummary s = tracker.summary();
  EXPECT_EQ(s.frames, 13);
  EXPECT_EQ(s.skippedFrames, 3);
  EXPECT_EQ(s.faults.size(), 3u);
  // The first frame has nothing to fall back on.
  NeedleTracker fresh(sequence().scene.nominalParams(), sequence().feedback, lineOptions(), nullptr);
  EXPECT_NE(
      test::errorOf([&] { fresh.process(0, std::numeric_limits<double>::quiet_NaN(), sequence().frames[0]); },
                    ErrorCode::InvalidArgument),
      "");
}

TEST(NeedleTrackerFaults, NonFiniteKinematicsRowsAreSkippedAndReported) {
  std::vector<FeedbackSample> feedback = sequence().feedback;
  // Three rows between frames 10 (0.667 s) and 11 (0.733 s), one between 20 and 21.
  int planted = 0;
  for (FeedbackSample& s : feedback) {
    if ((s.tCapture > 0.68 && s.tCapture < 0.72 && planted < 3) || (s.tCapture > 1.34 && s.tCapture < 1.36)) {
      (planted % 2 ? s.feedback.angle_deg : s.feedback.length_mm) = std::numeric_limits<double>::quiet_NaN();
      ++planted;
    }
  }
  ASSERT_EQ(planted, 4);
  NeedleTracker clean(sequence().scene.nominalParams(), sequence().feedback, lineOptions(), nullptr);
  NeedleTracker faulty(sequence().scene.nominalParams(), feedback, lineOptions(), nullptr);
  double worst = 0;
  for (int f = 0; f < kFrames; ++f) {
    const TrackedNeedleFrame a = clean.process(f, f / kFps, sequence().frames[f]);
    const TrackedNeedleFrame b = faulty.process(f, f / kFps, sequence().frames[f]);
    ASSERT_TRUE(b.ok) << "frame " << f;
    ASSERT_TRUE(b.fused.x.allFinite() && b.fused.P.allFinite()) << "frame " << f;
    const int expected = f == 11 ? 3 : f == 21 ? 1 : 0;
    EXPECT_EQ(b.badFeedbackRows, expected) << "frame " << f;
    EXPECT_EQ(hasFault(b, needle_fault::kFeedbackNotFinite), expected > 0) << "frame " << f;
    worst = std::max(worst, (a.fusedLine.tip() - b.fusedLine.tip()).norm());
  }
  std::printf("worst fused tip difference with 4 NaN kinematics rows: %.4f px\n", worst);
  EXPECT_LT(worst, 1.0);
  EXPECT_EQ(faulty.summary().badFeedbackRows, 4);
  // A stream with no finite row at all is refused.
  std::vector<FeedbackSample> allBad = sequence().feedback;
  for (FeedbackSample& s : allBad) s.feedback.length_mm = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(
      test::errorOf([&] { NeedleTracker(sequence().scene.nominalParams(), allBad, lineOptions(), nullptr); },
                    ErrorCode::InvalidArgument),
      "");
}

TEST(NeedleTrackerFaults, KinematicsThatStopEarlyLeaveTheDetectorsOnTheFusedLine) {
  std::vector<FeedbackSample> feedback = sequence().feedback;
  std::erase_if(feedback, [](const FeedbackSample& s) { return s.tCapture > 1.0; });
  NeedleTracker tracker(sequence().scene.nominalParams(), feedback, lineOptions(), nullptr);
  int stale = 0, houghFound = 0;
  double worst = 0, sum = 0;
  for (int f = 0; f < kFrames; ++f) {
    const TrackedNeedleFrame out = tracker.process(f, f / kFps, sequence().frames[f]);
    ASSERT_TRUE(out.ok) << "frame " << f;
    ASSERT_TRUE(out.fused.x.allFinite()) << "frame " << f;
    // Held for maxHoldSeconds (0.5 s) after the last row, then stale.
    const bool expectStale = out.t > 1.0 + 0.5 + 0.01;
    EXPECT_EQ(hasFault(out, needle_fault::kFeedbackStale), expectStale) << "frame " << f;
    if (!expectStale) continue;
    ++stale;
    EXPECT_FALSE(out.sources.at(NeedleSource::Kinematics).detection.ok);
    houghFound += out.sources.at(NeedleSource::Hough).detection.ok ? 1 : 0;
    worst = std::max(worst, tipError(out, f));
    sum += tipError(out, f);
  }
  std::printf("%d stale frames: Hough found the needle in %d, fused tip error mean %.2f px, worst %.2f px\n",
              stale, houghFound, sum / stale, worst);
  EXPECT_EQ(stale, kFrames - 23);
  EXPECT_EQ(tracker.summary().faults.at(needle_fault::kFeedbackStale), stale);
  // The detectors keep finding the needle around the fused line.
  EXPECT_GT(houghFound, stale / 2);
  EXPECT_LT(sum / stale, 6.0);
}

}  // namespace
}  // namespace strand
