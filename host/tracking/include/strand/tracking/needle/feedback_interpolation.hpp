// The actuator feedback at a frame's capture time: the kinematics stream runs
// at its own rate (100 Hz in Chen §4.1), so each frame takes the linear
// interpolation of the two samples whose capture times bracket it.
#pragma once

#include <optional>
#include <vector>

#include "strand/tracking/needle/kinematics.hpp"
#include "strand/tracking/needle/kinematics_io.hpp"

namespace strand::tracking::needle {

// The feedback at capture time t (s), linear between the bracketing samples
// of `stream` (capture times strictly increasing, as readFeedbackCsv
// guarantees); nullopt when t lies outside [first, last] capture time (no
// extrapolation) or the stream is empty.
std::optional<ActuatorFeedback> feedbackAtTime(const std::vector<FeedbackSample>& stream, double t);

}  // namespace strand::tracking::needle
