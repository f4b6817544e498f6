// The needle tracker's accuracy against the truth, as Chen reports it
// (CMU thesis, Table 4.1): for the fused estimate and for each detector, the
// tip error in mm and the angle error in degrees (mean ± sd over the frames
// where that estimator found the needle) and the dropout rate (the share of
// frames where it did not). `strand eval-needle` prints it.
//
// The track is track-needle's output, one JSON object per line: `frame`,
// `t`, the fused `tip` and `entry` [x, y] (px), `angle_deg`, `length_px`,
// `ok`, and `detectors`, an object keyed by detector (hough, ransac, flow,
// kinematics), each with `tip`, `entry`, `angle_deg`, `confidence`, `ok`.
// The truth is synth-needle's truth.jsonl (NeedleFrameTruth::toJson:
// `frame`, `tip`, `entry`, `angle_deg`, ...).
#pragma once

#include <Eigen/Core>
#include <map>
#include <string>
#include <vector>

#include "strand/io/json.hpp"

namespace strand::eval {

// One estimator (the fused track or one detector) at one frame.
struct NeedleEstimate {
  bool ok = false;
  Eigen::Vector2d tip = Eigen::Vector2d::Zero();  // px; meaningful when ok
  double angleDeg = 0.0;                          // entry -> tip, image axes (y down)
};

struct NeedleTrackRecord {
  int frame = 0;
  int line = 0;  // in the file, for messages
  NeedleEstimate fused;
  std::map<std::string, NeedleEstimate> detectors;
};

struct NeedleTruthRecord {
  int frame = 0;
  Eigen::Vector2d tip = Eigen::Vector2d::Zero();
  double angleDeg = 0.0;
};

// Read line by line (blank lines skipped). Io errors name the file and the
// line: not JSON, not an object, a missing or mistyped field (an ok
// estimate needs `tip` [x, y] and `angle_deg`, finite), a frame number
// repeated, no records at all.
std::vector<NeedleTrackRecord> readNeedleTrack(const std::string& path);
std::vector<NeedleTruthRecord> readNeedleTruth(const std::string& path);

// One row of Table 4.1.
struct NeedleErrorRow {
  std::string estimator;  // "fused", "hough", "ransac", "flow", "kinematics", ...
  int frames = 0;         // track frames that carry this estimator
  int okFrames = 0;       // of those, where it found the needle
  // Over the ok frames; sd is the sample standard deviation (n - 1), 0 for
  // one frame; all NaN when okFrames is 0.
  double tipMeanMm = 0, tipSdMm = 0;
  double angleMeanDeg = 0, angleSdDeg = 0;  // |angle - truth| wrapped to [0, 180]
  double dropoutPercent() const { return frames > 0 ? 100.0 * (frames - okFrames) / frames : 0.0; }
};

struct NeedleEvaluation {
  double pixelPitchMm = 0;
  int frames = 0;  // track frames evaluated
  // "fused" first, then hough, ransac, flow, kinematics, then any other
  // detector by name; a detector is listed when any frame carries it.
  std::vector<NeedleErrorRow> rows;
};

// Every track frame against the truth of the same frame number.
// InvalidArgument for a pixel pitch that is not finite and > 0 (naming
// --pixel-pitch), for an empty track or truth, and, naming the frame and its
// track line, when a track frame has no truth.
NeedleEvaluation evaluateNeedleTrack(const std::vector<NeedleTrackRecord>& track,
                                     const std::vector<NeedleTruthRecord>& truth, double pixelPitchMm);

io::Json toJson(const NeedleEvaluation& evaluation);

}  // namespace strand::eval
