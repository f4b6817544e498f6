// The thread tracker's motion model: a constant velocity on the control
// points, filtered over time. The thesis (Jackson 2016, section 3.8) names
// it as future work; here it is an alpha-beta filter with alpha = 1 (the
// iterated curve is taken as the position, since it is measured in the
// images to a fraction of a pixel) and beta = gain on the velocity:
//
//   v_k = v_{k-1} + gain (C_k - (C_{k-1} + v_{k-1} dt)) / dt
//       = (1 - gain) v_{k-1} + gain (C_k - C_{k-1}) / dt,
//
// dt in frames (a dropped frame counts two). The prediction for a frame dt
// ahead is C_k + v_k dt, on C_k's knots. When the iteration changed the
// number of control points (knots inserted or removed as the length
// changed), the velocity is carried to the new knots by least squares on
// the parameter u (both curves run from u = 0 to 1).
#pragma once

#include <optional>

#include "strand/tracking/thread_curve.hpp"

namespace strand::tracking {

struct ThreadVelocityOptions {
  double gain = 0.5;  // beta: 1 = the last frame-to-frame motion, smaller = smoother
  // The velocity is bounded (per control point, mm per frame) so that one
  // bad frame cannot throw the next prediction far off.
  double maxSpeedMmPerFrame = 10.0;
  void validate() const;
};

class ThreadVelocityModel {
 public:
  explicit ThreadVelocityModel(ThreadVelocityOptions options = {});

  // Forgets the motion (the next update starts from zero velocity).
  void reset();
  // The curve measured `frames` after the previous one (frames >= 1).
  void update(const ThreadCurve& measured, int frames);
  // The curve expected `frames` after the last measured one; the last one
  // itself when there is no velocity yet.
  ThreadCurve predict(int frames) const;
  // The velocity (mm per frame, one column per control point of the last
  // curve); zero before two measurements.
  Eigen::Matrix3Xd velocity() const;

 private:
  ThreadVelocityOptions options_;
  std::optional<ThreadCurve> last_;
  std::optional<Eigen::Matrix3Xd> velocity_;  // on last_'s knots
};

// Control-point vectors `values` on the knots of `from` re-expressed on the
// knots of `to` (least squares on 4 samples per control point of u in [0, 1]).
Eigen::Matrix3Xd reexpressOnKnots(const Eigen::Matrix3Xd& values, const Eigen::VectorXd& fromKnots,
                                  const ThreadCurve& to);

}  // namespace strand::tracking
