#include "strand/eval/needle_eval.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <limits>
#include <set>
#include <unordered_map>

#include "strand/error.hpp"
#include "strand/io/checked_file.hpp"
#include "strand/io/json_lines.hpp"

namespace strand::eval {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// The order of Table 4.1's columns; other detectors follow by name.
constexpr const char* kKnownDetectors[] = {"hough", "ransac", "flow", "kinematics"};

using LineContext = io::JsonLine;

const io::Json& field(const io::Json& object, const char* name, const LineContext& at,
                      const std::string& where) {
  const auto it = object.find(name);
  at.check(it != object.end(), "missing field '" + where + name + "'");
  return *it;
}

double number(const io::Json& object, const char* name, const LineContext& at, const std::string& where) {
  const io::Json& v = field(object, name, at, where);
  at.check(v.is_number(), "field '" + where + name + "' is not a number");
  const double d = v.get<double>();
  at.check(std::isfinite(d), "field '" + where + name + "' is not finite");
  return d;
}

Eigen::Vector2d point(const io::Json& object, const char* name, const LineContext& at,
                      const std::string& where) {
  const io::Json& v = field(object, name, at, where);
  at.check(v.is_array() && v.size() == 2 && v[0].is_number() && v[1].is_number(),
           "field '" + where + name + "' is not [x, y]");
  const Eigen::Vector2d p(v[0].get<double>(), v[1].get<double>());
  at.check(p.allFinite(), "field '" + where + name + "' is not finite");
  return p;
}

int frameNumber(const io::Json& object, const LineContext& at) {
  const io::Json& v = field(object, "frame", at, "");
  at.check(v.is_number_integer() && v.get<long long>() >= 0 && v.get<long long>() <= 1'000'000'000,
           "field 'frame' is not a frame number (an integer >= 0)");
  return static_cast<int>(v.get<long long>());
}

// An estimate: `ok`, and when ok its `tip` and `angle_deg`.
NeedleEstimate estimate(const io::Json& object, const LineContext& at, const std::string& where) {
  const io::Json& ok = field(object, "ok", at, where);
  at.check(ok.is_boolean(), "field '" + where + "ok' is not true or false");
  NeedleEstimate e;
  e.ok = ok.get<bool>();
  if (!e.ok) return e;
  e.tip = point(object, "tip", at, where);
  e.angleDeg = number(object, "angle_deg", at, where);
  return e;
}

struct Stats {
  double mean = kNaN, sd = kNaN;
};

Stats meanAndSd(const std::vector<double>& v) {
  Stats s;
  if (v.empty()) return s;
  double sum = 0;
  for (double x : v) sum += x;
  s.mean = sum / static_cast<double>(v.size());
  double ss = 0;
  for (double x : v) ss += (x - s.mean) * (x - s.mean);
  s.sd = v.size() > 1 ? std::sqrt(ss / static_cast<double>(v.size() - 1)) : 0.0;
  return s;
}

// |a - b| in degrees, wrapped to [0, 180].
double angleError(double a, double b) {
  const double d = std::fmod(std::abs(a - b), 360.0);
  return d > 180.0 ? 360.0 - d : d;
}

io::Json numberOrNull(double v) {
  return std::isfinite(v) ? io::Json(v) : io::Json();
}

}  // namespace

std::vector<NeedleTrackRecord> readNeedleTrack(const std::string& path) {
  std::vector<NeedleTrackRecord> out;
  std::unordered_map<int, int> seen;  // frame -> line
  io::readJsonLines(path, "a JSON Lines file", [&](const io::Json& j, const LineContext& at) {
    NeedleTrackRecord r;
    r.line = at.number;
    r.frame = frameNumber(j, at);
    const auto [it, fresh] = seen.emplace(r.frame, at.number);
    at.check(fresh, "frame " + std::to_string(r.frame) + " repeated (first on line " +
                        std::to_string(it->second) + ")");
    r.fused = estimate(j, at, "");
    if (const auto d = j.find("detectors"); d != j.end()) {
      at.check(d->is_object(), "field 'detectors' is not an object");
      for (const auto& [name, value] : d->items()) {
        at.check(value.is_object(), "field 'detectors." + name + "' is not an object");
        r.detectors[name] = estimate(value, at, "detectors." + name + ".");
      }
    }
    out.push_back(std::move(r));
  });
  return out;
}

std::vector<NeedleTruthRecord> readNeedleTruth(const std::string& path) {
  std::vector<NeedleTruthRecord> out;
  std::unordered_map<int, int> seen;
  io::readJsonLines(path, "a JSON Lines file", [&](const io::Json& j, const LineContext& at) {
    NeedleTruthRecord r;
    r.frame = frameNumber(j, at);
    const auto [it, fresh] = seen.emplace(r.frame, at.number);
    at.check(fresh, "frame " + std::to_string(r.frame) + " repeated (first on line " +
                        std::to_string(it->second) + ")");
    r.tip = point(j, "tip", at, "");
    r.angleDeg = number(j, "angle_deg", at, "");
    out.push_back(r);
  });
  return out;
}

NeedleEvaluation evaluateNeedleTrack(const std::vector<NeedleTrackRecord>& track,
                                     const std::vector<NeedleTruthRecord>& truth, double pixelPitchMm) {
  require(std::isfinite(pixelPitchMm) && pixelPitchMm > 0, ErrorCode::InvalidArgument, "--pixel-pitch",
          "must be > 0 mm per pixel, got " + io::Json(pixelPitchMm).dump());
  require(!track.empty(), ErrorCode::InvalidArgument, "eval-needle", "the track has no frames");
  require(!truth.empty(), ErrorCode::InvalidArgument, "eval-needle", "the truth has no frames");
  std::unordered_map<int, const NeedleTruthRecord*> byFrame;
  for (const NeedleTruthRecord& t : truth) byFrame[t.frame] = &t;

  // Estimator names in the row order.
  std::vector<std::string> names{"fused"};
  std::set<std::string> present;
  for (const NeedleTrackRecord& r : track)
    for (const auto& [name, e] : r.detectors) present.insert(name);
  for (const char* known : kKnownDetectors)
    if (present.erase(known) > 0) names.emplace_back(known);
  names.insert(names.end(), present.begin(), present.end());

  NeedleEvaluation ev;
  ev.pixelPitchMm = pixelPitchMm;
  ev.frames = static_cast<int>(track.size());
  for (const std::string& name : names) {
    NeedleErrorRow row;
    row.estimator = name;
    std::vector<double> tipMm, angleDeg;
    for (const NeedleTrackRecord& r : track) {
      const auto t = byFrame.find(r.frame);
      require(t != byFrame.end(), ErrorCode::InvalidArgument, "eval-needle",
              "track frame " + std::to_string(r.frame) + " (line " + std::to_string(r.line) +
                  ") has no truth: the track and the truth are of different sequences, or the truth is cut "
                  "short");
      const NeedleEstimate* e = nullptr;
      if (name == "fused") {
        e = &r.fused;
      } else if (const auto d = r.detectors.find(name); d != r.detectors.end()) {
        e = &d->second;
      }
      if (!e) continue;
      ++row.frames;
      if (!e->ok) continue;
      ++row.okFrames;
      tipMm.push_back((e->tip - t->second->tip).norm() * pixelPitchMm);
      angleDeg.push_back(angleError(e->angleDeg, t->second->angleDeg));
    }
    const Stats tip = meanAndSd(tipMm), angle = meanAndSd(angleDeg);
    row.tipMeanMm = tip.mean;
    row.tipSdMm = tip.sd;
    row.angleMeanDeg = angle.mean;
    row.angleSdDeg = angle.sd;
    ev.rows.push_back(row);
  }
  return ev;
}

io::Json toJson(const NeedleEvaluation& evaluation) {
  io::Json j;
  j["pixel_pitch_mm"] = evaluation.pixelPitchMm;
  j["frames"] = evaluation.frames;
  io::Json rows = io::Json::object();
  for (const NeedleErrorRow& r : evaluation.rows) {
    io::Json row;
    row["frames"] = r.frames;
    row["ok_frames"] = r.okFrames;
    row["dropout_percent"] = r.dropoutPercent();
    row["tip_error_mm"] = {{"mean", numberOrNull(r.tipMeanMm)}, {"sd", numberOrNull(r.tipSdMm)}};
    row["angle_error_deg"] = {{"mean", numberOrNull(r.angleMeanDeg)}, {"sd", numberOrNull(r.angleSdDeg)}};
    rows[r.estimator] = std::move(row);
  }
  j["estimators"] = std::move(rows);
  return j;
}

}  // namespace strand::eval
