#include "strand/tracking/needle/needle_filter.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <string>

#include "strand/error.hpp"

namespace strand::tracking::needle {
namespace {

void requirePositive(double v, const char* name) {
  require(std::isfinite(v) && v > 0, ErrorCode::InvalidArgument, std::string("filter.") + name,
          "must be > 0");
}

}  // namespace

TipEstimate tipOf(const State& x, const StateCovariance& P) {
  const double c = std::cos(x[kAngle]), s = std::sin(x[kAngle]), l = x[kLength];
  Eigen::Matrix<double, 2, 5> J;
  J << 1, 0, -l * s, c, 0,  //
      0, 1, l * c, s, 0;
  return {{x[kEntryX] + l * c, x[kEntryY] + l * s}, J * P * J.transpose()};
}

NeedleLine Estimate::line() const {
  return {{x[kEntryX], x[kEntryY]}, x[kAngle], x[kLength]};
}

Measurement measurementFromLine(int source, double tCapture, const NeedleLine& line,
                                const MeasurementCovariance& R, double confidence) {
  Measurement m;
  m.source = source;
  m.tCapture = tCapture;
  m.z << line.entry.x(), line.entry.y(), wrapAngle(line.angle), line.length;
  m.R = R;
  m.confidence = confidence;
  return m;
}

void FilterOptions::validate() const {
  requirePositive(historySeconds, "historySeconds");
  requirePositive(speedNoise, "speedNoise");
  requirePositive(entryNoise, "entryNoise");
  requirePositive(angleNoise, "angleNoise");
  requirePositive(gateChi2, "gateChi2");
  requirePositive(minConfidence, "minConfidence");
  requirePositive(initialSpeedVariance, "initialSpeedVariance");
}

Estimate predictEstimate(const Estimate& from, double t, const FilterOptions& o) {
  const double dt = t - from.t;
  Estimate out = from;
  out.t = t;
  if (dt == 0.0) return out;
  // Eq. 4.9: only l moves, at speed v; P' = F P Fᵀ + Q written out for the
  // one off-diagonal entry of F.
  out.x[kLength] += dt * from.x[kSpeed];
  StateCovariance& P = out.P;
  P.row(kLength) += dt * P.row(kSpeed);
  P.col(kLength) += dt * P.col(kSpeed);
  const double adt = std::abs(dt);
  P(kEntryX, kEntryX) += o.entryNoise * adt;
  P(kEntryY, kEntryY) += o.entryNoise * adt;
  P(kAngle, kAngle) += o.angleNoise * adt;
  P(kLength, kLength) += o.speedNoise * adt * adt * adt / 3.0;
  P(kLength, kSpeed) += o.speedNoise * dt * dt / 2.0;
  P(kSpeed, kLength) += o.speedNoise * dt * dt / 2.0;
  P(kSpeed, kSpeed) += o.speedNoise * adt;
  return out;
}

NeedleFilter::NeedleFilter(FilterOptions options) : options_(options) {
  options_.validate();
}

void NeedleFilter::initialize(double t, const State& x, const StateCovariance& P) {
  require(std::isfinite(t) && x.allFinite() && P.allFinite(), ErrorCode::InvalidArgument, "filter.initialize",
          "non-finite prior");
  initialized_ = true;
  base_ = {t, x, P};
  base_.x[kAngle] = wrapAngle(base_.x[kAngle]);
  entries_.clear();
}

void NeedleFilter::setRejected(Entry& entry, bool rejected) {
  if (entry.rejected == rejected) return;
  entry.rejected = rejected;
  std::size_t& count = rejected_[entry.m.source];
  count = rejected ? count + 1 : count - 1;
}

Estimate NeedleFilter::step(const Estimate& prior, Entry& entry) {
  Estimate est = predictEstimate(prior, entry.m.tCapture, options_);
  const Measurement& m = entry.m;
  // Eq. 4.10: H picks the first four states.
  MeasurementVector y = m.z - est.x.head<4>();
  y[kAngle] = wrapAngle(y[kAngle]);
  const MeasurementCovariance R = m.R / std::max(m.confidence, options_.minConfidence);
  const MeasurementCovariance S = est.P.topLeftCorner<4, 4>() + R;
  const Eigen::LLT<MeasurementCovariance> llt(S);
  const double d2 = y.dot(llt.solve(y));
  const bool reject = !(d2 <= options_.gateChi2);
  setRejected(entry, reject);
  if (reject) return est;
  // K = P Hᵀ S⁻¹; Joseph form keeps P symmetric and positive.
  const Eigen::Matrix<double, 5, 4> PHt = est.P.leftCols<4>();
  const Eigen::Matrix<double, 5, 4> K = llt.solve(PHt.transpose()).transpose();
  est.x += K * y;
  est.x[kAngle] = wrapAngle(est.x[kAngle]);
  StateCovariance IKH = StateCovariance::Identity();
  IKH.leftCols<4>() -= K;
  est.P = IKH * est.P * IKH.transpose() + K * R * K.transpose();
  return est;
}

AddResult NeedleFilter::add(const Measurement& m) {
  // Checked without building the messages unless they are needed: add() is
  // the hot path.
  const char* problem = nullptr;
  if (!(std::isfinite(m.tCapture) && m.z.allFinite() && m.R.allFinite()))
    problem = "non-finite time, value or covariance";
  else if (!(std::isfinite(m.confidence) && m.confidence >= 0))
    problem = "confidence must be >= 0";
  else if (m.R.llt().info() != Eigen::Success ||
           (m.R - m.R.transpose()).cwiseAbs().maxCoeff() > 1e-9 * m.R.norm())
    problem = "R must be symmetric positive definite";
  if (problem)
    throw Error(ErrorCode::InvalidArgument, "filter measurement (source " + std::to_string(m.source) + ")",
                problem);
  if (!initialized_) {
    State x;
    x << m.z, 0.0;
    StateCovariance P = StateCovariance::Zero();
    P.topLeftCorner<4, 4>() = m.R / std::max(m.confidence, options_.minConfidence);
    P(kSpeed, kSpeed) = options_.initialSpeedVariance;
    initialize(m.tCapture, x, P);
    ++pruned_;  // the initialising measurement counts as applied
    return AddResult::Applied;
  }
  const double newest = entries_.empty() ? base_.t : entries_.back().m.tCapture;
  if (m.tCapture < base_.t || m.tCapture < newest - options_.historySeconds) {
    ++tooOld_;
    return AddResult::TooOld;
  }
  // Time order, ties by source, so equal capture times replay the same way
  // whatever the arrival order.
  auto later = [](const Measurement& a, const Entry& e) {
    return a.tCapture < e.m.tCapture || (a.tCapture == e.m.tCapture && a.source < e.m.source);
  };
  auto pos = std::upper_bound(entries_.begin(), entries_.end(), m, later);
  if (pos != entries_.end()) ++rewinds_;
  const auto index = pos - entries_.begin();
  entries_.insert(pos, Entry{m, {}, false});
  Estimate state = index == 0 ? base_ : entries_[static_cast<std::size_t>(index - 1)].post;
  for (auto it = entries_.begin() + index; it != entries_.end(); ++it) {
    state = step(state, *it);
    it->post = state;
  }
  const AddResult result =
      entries_[static_cast<std::size_t>(index)].rejected ? AddResult::Rejected : AddResult::Applied;
  // Entries older than the horizon become the new base.
  const double horizon = entries_.back().m.tCapture - options_.historySeconds;
  while (!entries_.empty() && entries_.front().m.tCapture < horizon) {
    base_ = entries_.front().post;
    if (!entries_.front().rejected) ++pruned_;
    entries_.pop_front();  // its rejection, if any, stays in rejected_
  }
  return result;
}

Estimate NeedleFilter::latest() const {
  require(initialized_, ErrorCode::InvalidArgument, "filter", "not initialised");
  return entries_.empty() ? base_ : entries_.back().post;
}

Estimate NeedleFilter::predict(double t) const {
  require(initialized_, ErrorCode::InvalidArgument, "filter.predict", "not initialised");
  if (!(std::isfinite(t) && t >= base_.t))
    throw Error(
        ErrorCode::InvalidArgument, "filter.predict",
        "time " + std::to_string(t) + " is before the history (starts at " + std::to_string(base_.t) + ")");
  auto after = std::upper_bound(entries_.begin(), entries_.end(), t,
                                [](double v, const Entry& e) { return v < e.m.tCapture; });
  const Estimate& from = after == entries_.begin() ? base_ : std::prev(after)->post;
  return predictEstimate(from, t, options_);
}

FilterCounters NeedleFilter::counters() const {
  FilterCounters c;
  c.applied = pruned_;
  for (const auto& e : entries_)
    if (!e.rejected) ++c.applied;
  c.tooOld = tooOld_;
  c.rewinds = rewinds_;
  for (const auto& [source, n] : rejected_)
    if (n > 0) c.rejectedBySource[source] = n;
  return c;
}

std::size_t NeedleFilter::rejected(int source) const {
  const auto it = rejected_.find(source);
  return it == rejected_.end() ? 0 : it->second;
}

std::vector<double> publishTimes(double t0, double t1, double rate) {
  requirePositive(rate, "publishRate");
  require(std::isfinite(t0) && std::isfinite(t1), ErrorCode::InvalidArgument, "publishTimes",
          "non-finite time");
  std::vector<double> out;
  // Integer grid indices, so 100 Hz stays on multiples of 10 ms without drift;
  // the epsilon absorbs t·rate landing just below an integer.
  const auto first = static_cast<long long>(std::floor(t0 * rate + 1e-9)) + 1;
  const auto last = static_cast<long long>(std::floor(t1 * rate + 1e-9));
  for (long long k = first; k <= last; ++k) out.push_back(static_cast<double>(k) / rate);
  return out;
}

FilterPublisher::FilterPublisher(double rate) : rate_(rate) {
  requirePositive(rate, "publishRate");
}

std::vector<Estimate> FilterPublisher::publishUntil(const NeedleFilter& filter, double t) {
  if (!started_) {
    // The first sample is the first grid time at or after the history start.
    last_ = std::ceil(filter.historyStart() * rate_ - 1e-9) / rate_ - 0.5 / rate_;
    started_ = true;
  }
  std::vector<Estimate> out;
  if (t <= last_) return out;
  for (double ts : publishTimes(last_, t, rate_))
    if (ts >= filter.historyStart()) out.push_back(filter.predict(ts));
  last_ = t;
  return out;
}

}  // namespace strand::tracking::needle
