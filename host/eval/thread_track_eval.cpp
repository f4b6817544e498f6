#include "strand/eval/thread_track_eval.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <limits>
#include <map>
#include <set>

#include "strand/error.hpp"
#include "strand/io/checked_file.hpp"
#include "strand/io/json.hpp"
#include "strand/io/json_lines.hpp"

namespace strand::eval {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

using Line = io::JsonLine;

int frameOf(const io::Json& j, const Line& at, std::set<int>& seen) {
  at.check(j.contains("frame") && j["frame"].is_number_integer(), "no integer 'frame'");
  const int frame = j["frame"].get<int>();
  at.check(seen.insert(frame).second, "frame " + std::to_string(frame) + " appears twice");
  return frame;
}

double number(const io::Json& j, const char* key, const Line& at) {
  at.check(j.contains(key) && j[key].is_number(), std::string("no number '") + key + "'");
  const double v = j[key].get<double>();
  at.check(std::isfinite(v), std::string("'") + key + "' is not finite");
  return v;
}

Eigen::Matrix3Xd points(const io::Json& j, const Line& at) {
  at.check(j.contains("points_mm") && j["points_mm"].is_array(), "no array 'points_mm'");
  const io::Json& list = j["points_mm"];
  Eigen::Matrix3Xd out(3, static_cast<Eigen::Index>(list.size()));
  for (std::size_t i = 0; i < list.size(); ++i) {
    const io::Json& p = list[i];
    at.check(p.is_array() && p.size() == 3 && p[0].is_number() && p[1].is_number() && p[2].is_number(),
             "points_mm[" + std::to_string(i) + "] is not [x, y, z]");
    for (int k = 0; k < 3; ++k)
      out(k, static_cast<Eigen::Index>(i)) = p[static_cast<std::size_t>(k)].get<double>();
  }
  at.check(out.allFinite(), "points_mm holds a value that is not finite");
  return out;
}

}  // namespace

std::vector<TrackedThreadRecord> readThreadTrack(const std::string& path) {
  std::vector<TrackedThreadRecord> out;
  std::set<int> seen;
  io::readJsonLines(path, "a JSON Lines file", [&](const io::Json& j, const Line& at) {
    TrackedThreadRecord r;
    r.frame = frameOf(j, at, seen);
    at.check(j.contains("ok") && j["ok"].is_boolean(), "no boolean 'ok'");
    r.ok = j["ok"].get<bool>();
    if (j.contains("points_mm")) {
      r.pointsMm = points(j, at);
      r.lengthMm = number(j, "length_mm", at);
    }
    at.check(!r.ok || r.pointsMm.cols() >= 2, "an ok frame needs at least 2 points_mm");
    out.push_back(std::move(r));
  });
  return out;
}

std::vector<TrueThreadsRecord> readThreadTruth(const std::string& path) {
  std::vector<TrueThreadsRecord> out;
  std::set<int> seen;
  io::readJsonLines(path, "a JSON Lines file", [&](const io::Json& j, const Line& at) {
    TrueThreadsRecord r;
    r.frame = frameOf(j, at, seen);
    at.check(j.contains("threads") && j["threads"].is_array(), "no array 'threads'");
    for (const io::Json& t : j["threads"]) {
      at.check(t.is_object(), "a thread is not an object");
      r.lengthMm.push_back(number(t, "length_mm", at));
      r.pointsMm.push_back(points(t, at));
      at.check(r.pointsMm.back().cols() >= 2, "a thread needs at least 2 points_mm");
    }
    out.push_back(std::move(r));
  });
  return out;
}

CurveDistance curveDistance(const Eigen::Matrix3Xd& truth, const Eigen::Matrix3Xd& tracked) {
  require(truth.cols() >= 1 && tracked.cols() >= 2, ErrorCode::InvalidArgument, "curveDistance",
          "needs truth points and a tracked polyline of at least 2 points");
  CurveDistance d;
  double sum = 0;
  for (Eigen::Index i = 0; i < truth.cols(); ++i) {
    const Eigen::Vector3d p = truth.col(i);
    double best = std::numeric_limits<double>::infinity();
    for (Eigen::Index k = 0; k + 1 < tracked.cols(); ++k) {
      const Eigen::Vector3d a = tracked.col(k), ab = tracked.col(k + 1) - a;
      const double len2 = ab.squaredNorm();
      const double t = len2 > 0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
      best = std::min(best, (a + t * ab - p).squaredNorm());
    }
    sum += best;
    d.maxMm = std::max(d.maxMm, std::sqrt(best));
  }
  d.rmsMm = std::sqrt(sum / static_cast<double>(truth.cols()));
  return d;
}

ThreadTrackEvaluation evaluateThreadTrack(const std::vector<TrackedThreadRecord>& track,
                                          const std::vector<TrueThreadsRecord>& truth) {
  require(!track.empty(), ErrorCode::InvalidArgument, "eval-thread", "the track has no frames");
  std::map<int, const TrueThreadsRecord*> byFrame;
  for (const TrueThreadsRecord& t : truth) byFrame[t.frame] = &t;
  ThreadTrackEvaluation e;
  double sumAbs = 0, sumSq = 0;
  int okFrames = 0;
  e.maxAbsLengthErrorPercent = 0;
  for (const TrackedThreadRecord& r : track) {
    const auto it = byFrame.find(r.frame);
    require(it != byFrame.end(), ErrorCode::InvalidArgument, "eval-thread",
            "track frame " + std::to_string(r.frame) +
                " has no truth: the track and the truth are of different sequences");
    ThreadFrameError f;
    f.frame = r.frame;
    f.ok = r.ok;
    if (r.pointsMm.cols() >= 2 && !it->second->pointsMm.empty()) {
      for (std::size_t k = 0; k < it->second->pointsMm.size(); ++k) {
        const CurveDistance d = curveDistance(it->second->pointsMm[k], r.pointsMm);
        if (f.thread < 0 || d.rmsMm < f.distance.rmsMm) {
          f.thread = static_cast<int>(k);
          f.distance = d;
        }
      }
      const double trueLength = it->second->lengthMm[static_cast<std::size_t>(f.thread)];
      f.lengthErrorPercent = 100.0 * (r.lengthMm - trueLength) / trueLength;
    }
    if (!r.ok) {
      e.lostFrames.push_back(r.frame);
    } else if (f.thread >= 0) {
      ++okFrames;
      sumAbs += std::abs(f.lengthErrorPercent);
      sumSq += f.distance.rmsMm * f.distance.rmsMm;
      e.maxAbsLengthErrorPercent = std::max(e.maxAbsLengthErrorPercent, std::abs(f.lengthErrorPercent));
      e.maxMm = std::max(e.maxMm, f.distance.maxMm);
    }
    e.frames.push_back(f);
  }
  if (okFrames == 0) {
    e.meanAbsLengthErrorPercent = e.maxAbsLengthErrorPercent = e.rmsMm = e.maxMm = kNaN;
  } else {
    e.meanAbsLengthErrorPercent = sumAbs / okFrames;
    e.rmsMm = std::sqrt(sumSq / okFrames);
  }
  return e;
}

}  // namespace strand::eval
