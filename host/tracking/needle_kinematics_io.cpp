#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <limits>
#include <opencv2/core.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "strand/error.hpp"
#include "strand/io/checked_file.hpp"
#include "strand/tracking/needle/kinematics_io.hpp"

namespace strand::tracking::needle {
namespace {

constexpr const char* kColumns[4] = {"t_capture", "t_arrival", "length_mm", "angle_deg"};

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r\n");
  if (b == std::string::npos) return {};
  const auto e = s.find_last_not_of(" \t\r\n");
  return s.substr(b, e - b + 1);
}

std::vector<std::string> splitCsv(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  std::string field;
  while (std::getline(ss, field, ',')) out.push_back(trim(field));
  if (!line.empty() && line.back() == ',') out.emplace_back();
  return out;
}

// A data row's fields; every row has as many as the header.
std::vector<std::string> rowFields(const std::string& line, std::size_t width, const std::string& path,
                                   const std::string& where) {
  std::vector<std::string> fields = splitCsv(line);
  require(fields.size() == width, ErrorCode::Io, path,
          where + ": expected " + std::to_string(width) + " fields, got " + std::to_string(fields.size()));
  return fields;
}

}  // namespace

KinematicParams readKinematicParams(const std::string& path) {
  // Regular file, size cap and nesting limit before OpenCV's parser runs.
  cv::FileStorage fs = io::openFileStorageForReading(path);
  require(!fs.root().empty() && fs.root().isMap(), ErrorCode::Io, path,
          "not an OpenCV FileStorage YAML map of the kinematic parameters");
  Eigen::Matrix<double, KinematicParams::kCount, 1> v;
  for (int i = 0; i < KinematicParams::kCount; ++i) {
    const std::string name = KinematicParams::names()[i];
    const cv::FileNode node = fs[name];
    require(!node.empty() && !node.isNone(), ErrorCode::Io, path, "field '" + name + "': missing");
    require(node.isReal() || node.isInt(), ErrorCode::Io, path, "field '" + name + "': not a number");
    v[i] = static_cast<double>(node);
    require(std::isfinite(v[i]), ErrorCode::Io, path, "field '" + name + "': not finite");
  }
  const KinematicParams p = KinematicParams::fromVector(v);
  try {
    p.validate();
  } catch (const Error& e) {
    throw Error(ErrorCode::Io, path, e.what());
  }
  return p;
}

void writeKinematicParams(const std::string& path, const KinematicParams& params) {
  params.validate();
  // Written to memory, then out with every byte checked (a full disk fails).
  cv::FileStorage fs = io::openFileStorageForWriting(path);
  const auto v = params.toVector();
  for (int i = 0; i < KinematicParams::kCount; ++i) fs << KinematicParams::names()[i] << v[i];
  io::commitFileStorage(path, fs);
}

std::vector<FeedbackSample> readFeedbackCsv(const std::string& path, RowFaults faults) {
  io::requireRegularFile(path);
  require(
      std::filesystem::file_size(path) <= io::kMaxTextFileBytes, ErrorCode::Io, path,
      "larger than the " + std::to_string(io::kMaxTextFileBytes >> 20) + " MiB limit for a kinematics CSV");
  std::ifstream in(path);
  require(in.good(), ErrorCode::Io, path, "cannot open");
  std::string line;
  require(static_cast<bool>(std::getline(in, line)), ErrorCode::Io, path, "empty file (no header)");
  const std::vector<std::string> header = splitCsv(line);
  int column[4];
  for (int c = 0; c < 4; ++c) {
    column[c] = -1;
    for (std::size_t i = 0; i < header.size(); ++i)
      if (header[i] == kColumns[c]) column[c] = static_cast<int>(i);
    require(column[c] >= 0, ErrorCode::Io, path,
            std::string("line 1: missing column '") + kColumns[c] +
                "' (the header must name t_capture,t_arrival,length_mm,angle_deg)");
  }
  std::vector<FeedbackSample> out;
  for (int number = 2; std::getline(in, line); ++number) {
    if (trim(line).empty()) continue;
    const std::string where = "line " + std::to_string(number);
    const std::vector<std::string> fields = rowFields(line, header.size(), path, where);
    double value[4];
    for (int c = 0; c < 4; ++c) {
      const std::string& text = fields[static_cast<std::size_t>(column[c])];
      const std::string field = where + ", field '" + kColumns[c] + "'";
      char* end = nullptr;
      errno = 0;
      value[c] = std::strtod(text.c_str(), &end);
      require(!text.empty() && end == text.c_str() + text.size() && errno != ERANGE, ErrorCode::Io, path,
              field + ": not a number '" + text + "'");
      // The length and angle of a row may be kept as NaN; the times place the row.
      const bool keep = faults == RowFaults::Keep && c >= 2;
      if (keep && !std::isfinite(value[c])) value[c] = std::numeric_limits<double>::quiet_NaN();
      require(keep || std::isfinite(value[c]), ErrorCode::Io, path, field + ": not finite ('" + text + "')");
    }
    FeedbackSample s{value[0], value[1], {value[2], value[3]}};
    if (!out.empty())
      require(s.tCapture > out.back().tCapture, ErrorCode::Io, path,
              where + ", field 't_capture': times not increasing (" +
                  fields[static_cast<std::size_t>(column[0])] + " after the previous row's)");
    require(s.tArrival >= s.tCapture, ErrorCode::Io, path,
            where + ", field 't_arrival': earlier than t_capture");
    out.push_back(s);
  }
  require(!out.empty(), ErrorCode::Io, path, "no feedback rows after the header");
  return out;
}

void writeFeedbackCsv(const std::string& path, const std::vector<FeedbackSample>& samples) {
  std::ostringstream out;
  out << "t_capture,t_arrival,length_mm,angle_deg\n" << std::setprecision(17);
  for (const auto& s : samples)
    out << s.tCapture << ',' << s.tArrival << ',' << s.feedback.length_mm << ',' << s.feedback.angle_deg
        << '\n';
  // A temporary renamed over the target, every byte checked (docs/reliability.md).
  io::writeFileChecked(path, out.str());
}

// A CSV whose header names a column `t` (seconds on the
// kinematics' clock), one row per frame read, in order; other columns are
// ignored. Times finite and strictly increasing.
std::vector<double> readFrameTimesCsv(const std::string& path, RowFaults faults) {
  io::requireRegularFile(path);
  require(std::filesystem::file_size(path) <= io::kMaxTextFileBytes, ErrorCode::Io, path,
          "too large for a timestamps CSV");
  std::ifstream in(path);
  require(in.good(), ErrorCode::Io, path, "cannot open");
  std::string line;
  require(static_cast<bool>(std::getline(in, line)), ErrorCode::Io, path, "empty file (no header)");
  const std::vector<std::string> header = splitCsv(line);
  int column = -1;
  for (std::size_t i = 0; i < header.size(); ++i)
    if (header[i] == "t") column = static_cast<int>(i);
  require(column >= 0, ErrorCode::Io, path, "line 1: missing column 't' (capture time in seconds)");
  std::vector<double> times;
  for (int number = 2; std::getline(in, line); ++number) {
    if (trim(line).empty()) continue;
    const std::string where = "line " + std::to_string(number);
    const std::vector<std::string> fields = rowFields(line, header.size(), path, where);
    const std::string& text = fields[static_cast<std::size_t>(column)];
    char* end = nullptr;
    errno = 0;
    double t = std::strtod(text.c_str(), &end);
    const bool keep = faults == RowFaults::Keep;
    require(
        !text.empty() && end == text.c_str() + text.size() && errno != ERANGE && (keep || std::isfinite(t)),
        ErrorCode::Io, path, where + ", field 't': not a finite number '" + text + "'");
    if (!std::isfinite(t)) t = std::numeric_limits<double>::quiet_NaN();
    require(keep || times.empty() || t > times.back(), ErrorCode::Io, path,
            where + ", field 't': times not increasing");
    times.push_back(t);
  }
  require(!times.empty(), ErrorCode::Io, path, "no rows after the header");
  return times;
}

}  // namespace strand::tracking::needle
