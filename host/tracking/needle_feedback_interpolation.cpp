#include <algorithm>
#include <cmath>

#include "strand/tracking/needle/feedback_interpolation.hpp"

namespace strand::tracking::needle {

std::optional<ActuatorFeedback> feedbackAtTime(const std::vector<FeedbackSample>& stream, double t) {
  if (stream.empty() || !std::isfinite(t) || t < stream.front().tCapture || t > stream.back().tCapture)
    return std::nullopt;
  // The first sample captured after t (or the last one, at t == its time).
  auto after = std::upper_bound(stream.begin(), stream.end(), t,
                                [](double time, const FeedbackSample& s) { return time < s.tCapture; });
  if (after == stream.end()) return stream.back().feedback;
  const FeedbackSample& b = *after;
  const FeedbackSample& a = *(after - 1);
  const double w = (t - a.tCapture) / (b.tCapture - a.tCapture);
  ActuatorFeedback f;
  f.length_mm = (1 - w) * a.feedback.length_mm + w * b.feedback.length_mm;
  f.angle_deg = (1 - w) * a.feedback.angle_deg + w * b.feedback.angle_deg;
  return f;
}

}  // namespace strand::tracking::needle
