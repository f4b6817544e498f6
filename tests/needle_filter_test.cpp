// The needle fusion EKF (Chen §4.1.4, Eqs. 4.7–4.10) on simulated
// constant-speed insertions: convergence, arrival-order independence with
// history rewinds, the history limit, the Mahalanobis gate, adaptive R,
// angle wrap-around, the tip's covariance and the fixed-rate publisher.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "strand/error.hpp"
#include "strand/tracking/needle/needle_filter.hpp"
#include "strand/tracking/needle/needle_line.hpp"

using namespace strand;
using namespace strand::tracking::needle;

namespace {

enum Source { kKinematics = 0, kHough = 1, kFlow = 2 };

// The true needle: entry (60, 20), 40 degrees, 10 px in at t = 0, 40 px/s.
NeedleLine truthAt(double t) {
  return {{60.0, 20.0}, 0.7, 10.0 + 40.0 * t};
}

MeasurementCovariance covariance(double entry, double angle, double length) {
  return Eigen::Vector4d(entry * entry, entry * entry, angle * angle, length * length).asDiagonal();
}

struct Delivery {
  Measurement m;
  double tArrival;
};

// Kinematics at 100 Hz (5 ms late), Hough and flow at 30 Hz (40–100 ms late,
// so they arrive out of order), each with its own noise.
std::vector<Delivery> simulate(double duration, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n(0.0, 1.0);
  std::uniform_real_distribution<double> delay(0.04, 0.1);
  std::vector<Delivery> out;
  auto add = [&](int source, double t, double sEntry, double sAngle, double sLength, double late) {
    NeedleLine line = truthAt(t);
    line.entry += sEntry * Eigen::Vector2d(n(rng), n(rng));
    line.angle += sAngle * n(rng);
    line.length += sLength * n(rng);
    out.push_back({measurementFromLine(source, t, line, covariance(sEntry, sAngle, sLength)), t + late});
  };
  for (int k = 0; k * 0.01 <= duration; ++k) add(kKinematics, k * 0.01, 2.0, 0.02, 3.0, 0.005);
  for (int k = 0; k / 30.0 <= duration; ++k) {
    add(kHough, k / 30.0 + 0.002, 1.0, 0.01, 1.0, delay(rng));
    add(kFlow, k / 30.0 + 0.004, 4.0, 0.05, 4.0, delay(rng));
  }
  return out;
}

std::vector<Delivery> byCapture(std::vector<Delivery> d) {
  std::stable_sort(d.begin(), d.end(),
                   [](const Delivery& a, const Delivery& b) { return a.m.tCapture < b.m.tCapture; });
  return d;
}

std::vector<Delivery> byArrival(std::vector<Delivery> d) {
  std::stable_sort(d.begin(), d.end(),
                   [](const Delivery& a, const Delivery& b) { return a.tArrival < b.tArrival; });
  return d;
}

void initializeAtTruth(NeedleFilter& f) {
  const NeedleLine l = truthAt(0.0);
  State x;
  x << l.entry, l.angle, l.length, 0.0;
  StateCovariance P = Eigen::Matrix<double, 5, 1>(25, 25, 0.01, 25, 2500).asDiagonal();
  f.initialize(0.0, x, P);
}

}  // namespace

TEST(NeedleFilter, ConvergesOnAConstantSpeedInsertion) {
  FilterOptions o;
  o.historySeconds = 5.0;  // keep the whole run, to read its last second back
  NeedleFilter filter(o);
  for (const auto& d : byArrival(simulate(3.0, 11))) filter.add(d.m);  // initialised by the first
  EXPECT_EQ(filter.counters().tooOld, 0u);
  EXPECT_GT(filter.counters().rewinds, 0u);
  // Over the last second: the tip within a pixel, the speed within 3 px/s.
  double tipError = 0, speedError = 0;
  const std::vector<double> times = publishTimes(2.0, 3.0, 100.0);
  for (double t : times) {
    const Estimate e = filter.predict(t);
    tipError += (e.tip().tip - truthAt(t).tip()).norm();
    speedError += std::abs(e.x[kSpeed] - 40.0);
    EXPECT_NEAR(e.x[kAngle], truthAt(t).angle, 0.01);
  }
  tipError /= static_cast<double>(times.size());
  speedError /= static_cast<double>(times.size());
  std::printf("fusion: mean tip error %.3f px, mean speed error %.3f px/s over the last second\n", tipError,
              speedError);
  EXPECT_LT(tipError, 1.0);
  EXPECT_LT(speedError, 3.0);
  // The filter is more certain than its best single detector (1 px per axis).
  EXPECT_LT(std::sqrt(filter.latest().tip().covariance.trace()), std::sqrt(2.0));
}

// The target: the same measurements delivered shuffled within
// 100 ms give the same fused track as in-order delivery, within 0.1 px. The
// track is published 150 ms behind the newest arrival, so it covers every
// measurement of its time.
TEST(NeedleFilter, ShuffledDeliveryGivesTheInOrderTrack) {
  const std::vector<Delivery> all = simulate(2.0, 5);
  const std::vector<Delivery> inOrder = byCapture(all);
  const std::vector<Delivery> shuffled = byArrival(all);
  ASSERT_NE(std::equal(inOrder.begin(), inOrder.end(), shuffled.begin(),
                       [](const Delivery& a, const Delivery& b) { return a.m.tCapture == b.m.tCapture; }),
            true);
  auto track = [](const std::vector<Delivery>& order, bool useArrival, std::size_t* rewinds) {
    NeedleFilter filter;
    initializeAtTruth(filter);
    std::vector<Eigen::Vector2d> tips;
    std::size_t next = 0;
    for (int step = 1; step <= 220; ++step) {
      const double clock = step * 0.01;
      while (next < order.size() &&
             (useArrival ? order[next].tArrival : order[next].m.tCapture) <= clock + 1e-12)
        filter.add(order[next++].m);
      const double t = clock - 0.15;
      if (t > 0.0) tips.push_back(filter.predict(t).tip().tip);
    }
    *rewinds = filter.counters().rewinds;
    EXPECT_EQ(filter.counters().tooOld, 0u);
    return tips;
  };
  std::size_t rewindsInOrder = 0, rewindsShuffled = 0;
  const auto a = track(inOrder, false, &rewindsInOrder);
  const auto b = track(shuffled, true, &rewindsShuffled);
  EXPECT_EQ(rewindsInOrder, 0u);
  EXPECT_GT(rewindsShuffled, 50u);
  ASSERT_EQ(a.size(), b.size());
  ASSERT_GT(a.size(), 150u);
  double worst = 0;
  for (std::size_t i = 0; i < a.size(); ++i) worst = std::max(worst, (a[i] - b[i]).norm());
  std::printf("shuffled vs in-order: worst tip difference %.3g px over %zu samples, %zu rewinds\n", worst,
              a.size(), rewindsShuffled);
  EXPECT_LT(worst, 0.1);
  // And the track is a real one, not a constant: it follows the insertion.
  EXPECT_GT((a.back() - a.front()).norm(), 40.0);
}

TEST(NeedleFilter, MeasurementsOlderThanTheHistoryAreDroppedAndCounted) {
  FilterOptions o;
  o.historySeconds = 0.2;
  NeedleFilter filter(o);
  initializeAtTruth(filter);
  for (const auto& d : byCapture(simulate(1.0, 2)))
    if (d.m.source == kKinematics) filter.add(d.m);
  const Estimate before = filter.latest();
  Measurement late = measurementFromLine(kHough, 0.7, truthAt(0.7), covariance(1, 0.01, 1));
  EXPECT_EQ(filter.add(late), AddResult::TooOld);
  late = measurementFromLine(kHough, 0.85, truthAt(0.85), covariance(1, 0.01, 1));  // inside: a rewind
  EXPECT_EQ(filter.add(late), AddResult::Applied);
  EXPECT_EQ(filter.counters().tooOld, 1u);
  EXPECT_EQ(filter.counters().rewinds, 1u);
  // The history starts at the last entry before the horizon 1.0 - 0.2.
  EXPECT_LT(filter.historyStart(), 0.8);
  EXPECT_GE(filter.historyStart(), 0.8 - 0.01 - 1e-9);
  EXPECT_NE(filter.latest().x, before.x);  // the late one changed the newest estimate
  EXPECT_THROW(filter.predict(0.5), Error);
}

TEST(NeedleFilter, GateRejectsAGrossOutlierAndCountsItPerSource) {
  NeedleFilter filter;
  initializeAtTruth(filter);
  for (const auto& d : byCapture(simulate(1.0, 9))) filter.add(d.m);
  const std::size_t flowBefore = filter.rejected(kFlow);
  const std::size_t houghBefore = filter.rejected(kHough);
  NeedleLine wrong = truthAt(1.02);
  wrong.entry += Eigen::Vector2d(200, -150);
  const Estimate before = filter.predict(1.02);
  EXPECT_EQ(filter.add(measurementFromLine(kFlow, 1.02, wrong, covariance(4, 0.05, 4))), AddResult::Rejected);
  EXPECT_EQ(filter.rejected(kFlow), flowBefore + 1);
  EXPECT_EQ(filter.rejected(kHough), houghBefore);
  EXPECT_LT((filter.latest().x - before.x).norm(), 1e-12);
  // A late good measurement replays the history: the outlier stays rejected
  // and is counted once.
  EXPECT_EQ(filter.add(measurementFromLine(kHough, 1.015, truthAt(1.015), covariance(1, 0.01, 1))),
            AddResult::Applied);
  EXPECT_EQ(filter.rejected(kFlow), flowBefore + 1);
  EXPECT_EQ(filter.counters().rejectedBySource.at(kFlow), flowBefore + 1);
}

TEST(NeedleFilter, LowConfidenceDetectionsMoveTheStateLess) {
  auto shift = [](double confidence) {
    NeedleFilter filter;
    State x;
    x << 60, 20, 0.7, 10, 40;
    filter.initialize(0.0, x, Eigen::Matrix<double, 5, 1>(1, 1, 0.01, 1, 1).asDiagonal());
    NeedleLine off = truthAt(0.1);
    off.entry.x() += 3.0;
    filter.add(measurementFromLine(kHough, 0.1, off, covariance(1, 0.01, 1), confidence));
    return filter.latest().x[kEntryX] - 60.0;
  };
  EXPECT_GT(shift(1.0), 1.0);
  EXPECT_LT(shift(0.1), 0.5 * shift(1.0));
  EXPECT_GT(shift(0.1), 0.0);
}

TEST(NeedleFilter, AngleWrapsAroundPi) {
  NeedleFilter filter;
  State x;
  x << 100, 50, M_PI - 0.01, 30, 0;
  filter.initialize(0.0, x, Eigen::Matrix<double, 5, 1>(4, 4, 0.01, 4, 1).asDiagonal());
  Measurement m;
  m.tCapture = 0.01;
  m.z << 100, 50, -M_PI + 0.01, 30;  // 0.02 rad away across the cut
  m.R = covariance(1, 0.1, 1);
  EXPECT_EQ(filter.add(m), AddResult::Applied);
  const double a = filter.latest().x[kAngle];
  EXPECT_GT(std::abs(a), M_PI - 0.02);  // near ±pi, not pulled towards 0
  EXPECT_LE(a, M_PI);
  EXPECT_GT(a, -M_PI);
}

TEST(NeedleFilter, TipCovarianceIsTheJacobianOfTheTip) {
  State x;
  x << 10, 20, 0.6, 50, 3;
  StateCovariance P = StateCovariance::Identity();
  P(kAngle, kAngle) = 0.001;
  P(kLength, kEntryX) = P(kEntryX, kLength) = 0.3;
  const TipEstimate tip = tipOf(x, P);
  EXPECT_LT((tip.tip - Eigen::Vector2d(10 + 50 * std::cos(0.6), 20 + 50 * std::sin(0.6))).norm(), 1e-12);
  Eigen::Matrix<double, 2, 5> J;
  for (int j = 0; j < 5; ++j) {
    State a = x, b = x;
    a[j] += 1e-6;
    b[j] -= 1e-6;
    J.col(j) = (tipOf(a, P).tip - tipOf(b, P).tip) / 2e-6;
  }
  EXPECT_LT((tip.covariance - J * P * J.transpose()).cwiseAbs().maxCoeff(), 1e-6);
}

TEST(NeedleFilter, PublishesAt100HzOnTheGrid) {
  const std::vector<double> times = publishTimes(0.003, 0.051, 100.0);
  ASSERT_EQ(times.size(), 5u);
  for (int i = 0; i < 5; ++i) EXPECT_NEAR(times[static_cast<std::size_t>(i)], 0.01 * (i + 1), 1e-15);
  EXPECT_EQ(publishTimes(0.1, 0.2, 100.0).size(), 10u);  // (0.1, 0.2]: 0.11 ... 0.20
  EXPECT_EQ(publishTimes(0.0, 1.0, 30.0).size(), 30u);

  NeedleFilter filter;
  initializeAtTruth(filter);
  FilterPublisher publisher;
  std::vector<Estimate> samples;
  const auto deliveries = byArrival(simulate(0.5, 4));
  std::size_t next = 0;
  for (double frame = 1.0 / 30; frame < 0.5; frame += 1.0 / 30) {  // publish between frames
    while (next < deliveries.size() && deliveries[next].tArrival <= frame) filter.add(deliveries[next++].m);
    const Estimate newest = filter.latest();
    for (const auto& s : publisher.publishUntil(filter, frame)) samples.push_back(s);
    EXPECT_EQ(filter.latest().x, newest.x);  // publishing does not change the filter
  }
  ASSERT_GT(samples.size(), 40u);
  EXPECT_NEAR(samples.front().t, 0.0, 1e-12);
  for (std::size_t i = 1; i < samples.size(); ++i) EXPECT_NEAR(samples[i].t - samples[i - 1].t, 0.01, 1e-9);
  // Predicted samples move with the needle.
  EXPECT_GT(samples.back().x[kLength], samples.front().x[kLength] + 10.0);
}

TEST(NeedleFilter, BadMeasurementsAreInvalidArguments) {
  NeedleFilter filter;
  initializeAtTruth(filter);
  Measurement m = measurementFromLine(kHough, 0.1, truthAt(0.1), covariance(1, 0.01, 1));
  m.z[0] = NAN;
  EXPECT_THROW(filter.add(m), Error);
  m = measurementFromLine(kHough, 0.1, truthAt(0.1), covariance(1, 0.01, 1));
  m.R(0, 0) = -1;
  EXPECT_THROW(filter.add(m), Error);
  m = measurementFromLine(kHough, 0.1, truthAt(0.1), covariance(1, 0.01, 1), -0.5);
  EXPECT_THROW(filter.add(m), Error);
  FilterOptions o;
  o.historySeconds = 0;
  EXPECT_THROW(NeedleFilter{o}, Error);
}

TEST(NeedleLines, BoxesAndIntersectionOverUnion) {
  const Box a{0, 0, 10, 10}, b{5, 0, 15, 10}, c{20, 20, 30, 30};
  EXPECT_DOUBLE_EQ(intersectionOverUnion(a, a), 1.0);
  EXPECT_DOUBLE_EQ(intersectionOverUnion(a, b), 50.0 / 150.0);
  EXPECT_DOUBLE_EQ(intersectionOverUnion(a, c), 0.0);
  const NeedleLine vertical{{50, 0}, M_PI / 2, 40};
  const Box box = boundingBox(vertical, 10);
  EXPECT_NEAR(box.x0, 40, 1e-9);
  EXPECT_NEAR(box.x1, 60, 1e-9);
  EXPECT_NEAR(box.y1, 50, 1e-9);
  EXPECT_NEAR(detectionConfidence(vertical, vertical), 1.0, 1e-12);
  NeedleLine shifted = vertical;
  shifted.entry.x() += 10;
  EXPECT_NEAR(detectionConfidence(shifted, vertical), 1.0 / 3.0, 1e-9);
  const NeedleLine fromTip = lineFromTip({80, 60}, std::atan2(60, 40), 0.0);
  EXPECT_LT((fromTip.entry - Eigen::Vector2d(40, 0)).norm(), 1e-9);
  EXPECT_NEAR(fromTip.length, std::hypot(40, 60), 1e-9);
  EXPECT_THROW(lineFromTip({80, 60}, 0.0, 0.0), Error);
  EXPECT_NEAR(wrapAngle(3 * M_PI), M_PI, 1e-12);
  EXPECT_NEAR(wrapAngle(-M_PI), M_PI, 1e-12);
}
