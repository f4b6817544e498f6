// The fusion filter of Chen §4.1.4 (Eqs. 4.7–4.10): an EKF on
// X = [p_x, p_y, θ, l, v] (entry point, angle, inserted length and speed in
// image pixels and radians) with the constant-speed model of Eq. 4.9 and the
// measurement [p_x, p_y, θ, l] of Eq. 4.10 from every detector and from the
// kinematics.
//
// Measurements carry their capture time and arrive later, in any order. The
// filter keeps the posterior after every measurement of the last
// historySeconds; a late one rewinds to its capture time, is applied, and the
// later ones are re-applied (robot_localization's scheme), so the track does
// not depend on the arrival order. Measurements older than the history are
// dropped and counted.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <deque>
#include <map>
#include <vector>

#include "strand/tracking/needle/needle_line.hpp"

namespace strand::tracking::needle {

using State = Eigen::Matrix<double, 5, 1>;
using StateCovariance = Eigen::Matrix<double, 5, 5>;
using MeasurementVector = Eigen::Matrix<double, 4, 1>;
using MeasurementCovariance = Eigen::Matrix<double, 4, 4>;

enum StateIndex { kEntryX = 0, kEntryY = 1, kAngle = 2, kLength = 3, kSpeed = 4 };

// Tip = entry + l·(cos θ, sin θ), with its covariance J P Jᵀ.
struct TipEstimate {
  Eigen::Vector2d tip = Eigen::Vector2d::Zero();
  Eigen::Matrix2d covariance = Eigen::Matrix2d::Zero();
};
TipEstimate tipOf(const State& x, const StateCovariance& P);

struct Estimate {
  double t = 0.0;
  State x = State::Zero();
  StateCovariance P = StateCovariance::Identity();
  TipEstimate tip() const { return tipOf(x, P); }
  NeedleLine line() const;
};

struct Measurement {
  int source = 0;         // detector id (kinematics, Hough, flow, ...), counted separately
  double tCapture = 0.0;  // seconds, the frames' clock
  MeasurementVector z = MeasurementVector::Zero();              // [p_x, p_y, θ, l]
  MeasurementCovariance R = MeasurementCovariance::Identity();  // before the confidence
  double confidence = 1.0;  // R is divided by max(confidence, minConfidence)
};

// A measurement from a detected (or kinematic) needle line.
Measurement measurementFromLine(int source, double tCapture, const NeedleLine& line,
                                const MeasurementCovariance& R, double confidence = 1.0);

struct FilterOptions {
  double historySeconds = 0.5;        // how far back a late measurement may reach
  double speedNoise = 25.0;           // px²/s³: white acceleration driving l and v
  double entryNoise = 1.0;            // px²/s: random walk of the entry point
  double angleNoise = 1e-4;           // rad²/s: random walk of the angle
  double gateChi2 = 18.47;            // Mahalanobis² gate, chi² with 4 dof at 99.9 %
  double minConfidence = 0.05;        // floor of the adaptive-R divisor
  double initialSpeedVariance = 1e4;  // px²/s², when the first measurement initialises
  void validate() const;
};

enum class AddResult { Applied, Rejected, TooOld };

struct FilterCounters {
  std::size_t applied = 0;  // measurements taken in (kept history counts its current outcome)
  std::size_t tooOld = 0;   // dropped: older than the history
  std::size_t rewinds = 0;  // arrivals that re-filtered the history
  std::map<int, std::size_t> rejectedBySource;  // gate rejections per source
};

class NeedleFilter {
 public:
  explicit NeedleFilter(FilterOptions options = {});

  // Sets the prior at time t; without it the first measurement initialises
  // the filter (state z with zero speed, covariance R and
  // initialSpeedVariance).
  void initialize(double t, const State& x, const StateCovariance& P);
  bool initialized() const { return initialized_; }

  // InvalidArgument for non-finite values, a non-positive-definite R or a
  // negative confidence.
  AddResult add(const Measurement& m);

  // The estimate at the newest measurement (or the prior).
  Estimate latest() const;
  // The estimate at time t from the newest history entry at or before t,
  // predicted forward; the filter does not change. InvalidArgument before
  // the history or before initialisation.
  Estimate predict(double t) const;
  // The oldest time predict() accepts.
  double historyStart() const { return base_.t; }
  std::size_t historySize() const { return entries_.size(); }

  FilterCounters counters() const;
  std::size_t rejected(int source) const;
  const FilterOptions& options() const { return options_; }

 private:
  struct Entry {
    Measurement m;
    Estimate post;
    bool rejected = false;
  };
  Estimate step(const Estimate& prior, Entry& entry);
  void setRejected(Entry& entry, bool rejected);

  FilterOptions options_;
  bool initialized_ = false;
  Estimate base_;  // the state before the oldest entry
  std::deque<Entry> entries_;
  std::size_t tooOld_ = 0;
  std::size_t rewinds_ = 0;
  std::size_t pruned_ = 0;               // applied measurements that left the history
  std::map<int, std::size_t> rejected_;  // history flags plus pruned rejections
};

// Prediction through the motion model (Eq. 4.9) with its process noise.
Estimate predictEstimate(const Estimate& from, double t, const FilterOptions& options);

// The fixed-rate publication grid: the multiples of 1/rate in (t0, t1].
std::vector<double> publishTimes(double t0, double t1, double rate);

// Publishes the filter at a fixed rate (100 Hz by default) between frames,
// by prediction. Each call yields the grid samples since the previous call.
class FilterPublisher {
 public:
  explicit FilterPublisher(double rate = 100.0);
  // The samples at the grid times in (last published, t]; the first call
  // starts at the filter's history start. Grid times that have already left
  // the history (calls further apart than historySeconds) are skipped.
  std::vector<Estimate> publishUntil(const NeedleFilter& filter, double t);
  double rate() const { return rate_; }

 private:
  double rate_;
  bool started_ = false;
  double last_ = 0.0;
};

}  // namespace strand::tracking::needle
