// The kinematics' files: the calibration (OpenCV FileStorage YAML with the
// eight fields of KinematicParams) and the actuator feedback (CSV with the
// header t_capture,t_arrival,length_mm,angle_deg; times in seconds on the
// frames' clock). Errors are strand::Error naming the file, line and field.
#pragma once

#include <string>
#include <vector>

#include "strand/tracking/needle/kinematics.hpp"

namespace strand::tracking::needle {

KinematicParams readKinematicParams(const std::string& path);
void writeKinematicParams(const std::string& path, const KinematicParams& params);

struct FeedbackSample {
  double tCapture = 0.0;  // seconds
  double tArrival = 0.0;  // seconds, >= tCapture
  ActuatorFeedback feedback;
};

// What a reader does with a row whose values are faulty but whose place in
// the stream is clear: refuse the file (bad input), or keep the row for the
// tracker to skip and report (track-needle --tolerate-faults).
enum class RowFaults { Refuse, Keep };

// Columns may come in any order; extra columns are ignored. Capture times
// must be strictly increasing. With RowFaults::Keep a non-finite length or
// angle ("nan", "inf") is kept as NaN.
std::vector<FeedbackSample> readFeedbackCsv(const std::string& path, RowFaults faults = RowFaults::Refuse);
void writeFeedbackCsv(const std::string& path, const std::vector<FeedbackSample>& samples);

// Frame capture times (the --timestamps file of track-needle and
// calibrate-needle): a CSV whose header names a column `t` (seconds on the
// kinematics' clock), one row per frame, in order; other columns ignored.
// Throws Io naming the file and line for a missing column, a non-finite or
// non-increasing time, or no rows. With RowFaults::Keep non-finite times
// (as NaN) and times that repeat or go back are kept.
std::vector<double> readFrameTimesCsv(const std::string& path, RowFaults faults = RowFaults::Refuse);

}  // namespace strand::tracking::needle
