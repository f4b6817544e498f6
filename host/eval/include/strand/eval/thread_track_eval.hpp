// The thread tracker's accuracy against the truth (Jackson 2016, section
// 3.7, Eq. 3.21-3.23): per frame, the length error in % and the RMS and
// maximum distance from the true curve to the tracked one (from every truth
// point, every 1 mm along the thread, to the nearest point of the tracked
// polyline, every 1 mm along the curve), and the lost frames. `strand
// eval-thread` prints it.
//
// The track is track-thread's output: one JSON object per line with `frame`,
// `ok`, `length_mm` and `points_mm` ([[x, y, z], ...], mm). The truth is
// synth-thread's truth.jsonl: `frame` and `threads`, each with `length_mm`
// and `points_mm`; a tracked curve is compared with the nearest true thread
// (by RMS), so a scene with two threads scores the one it follows.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

namespace strand::eval {

struct TrackedThreadRecord {
  int frame = 0;
  bool ok = false;
  double lengthMm = 0.0;
  Eigen::Matrix3Xd pointsMm;  // empty when the frame has no curve
};

struct TrueThreadsRecord {
  int frame = 0;
  std::vector<double> lengthMm;            // one per thread
  std::vector<Eigen::Matrix3Xd> pointsMm;  // one per thread
};

// Read line by line (blank lines skipped). Io errors name the file and line:
// not JSON, not an object, a missing or mistyped field, a repeated frame,
// no records at all.
std::vector<TrackedThreadRecord> readThreadTrack(const std::string& path);
std::vector<TrueThreadsRecord> readThreadTruth(const std::string& path);

struct CurveDistance {
  double rmsMm = 0.0, maxMm = 0.0;
};
// Eq. 3.21-3.23 discretised: from every column of `truth` to the nearest
// point of the polyline `tracked` (segments between its columns).
CurveDistance curveDistance(const Eigen::Matrix3Xd& truth, const Eigen::Matrix3Xd& tracked);

struct ThreadFrameError {
  int frame = 0;
  bool ok = false;
  int thread = -1;                  // the true thread compared (-1: no curve)
  double lengthErrorPercent = 0.0;  // signed, (tracked - true) / true
  CurveDistance distance;
};

struct ThreadTrackEvaluation {
  std::vector<ThreadFrameError> frames;  // the track's frames, in order
  std::vector<int> lostFrames;           // ok false
  // Over the ok frames (NaN when none): mean and max |length error|, the RMS
  // of the per-frame RMS distances and the max of the maxima.
  double meanAbsLengthErrorPercent = 0.0, maxAbsLengthErrorPercent = 0.0;
  double rmsMm = 0.0, maxMm = 0.0;
};

// InvalidArgument when a track frame has no truth (different sequences).
ThreadTrackEvaluation evaluateThreadTrack(const std::vector<TrackedThreadRecord>& track,
                                          const std::vector<TrueThreadsRecord>& truth);

}  // namespace strand::eval
