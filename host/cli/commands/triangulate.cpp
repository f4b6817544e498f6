// strand triangulate --rig rig.yml --points pts.csv --out xyz.csv: matched
// pixels of a calibrated rig to 3-D points in the left camera frame (mm),
// with each view's reprojection residual (geometry/triangulation.hpp).
//
// pts.csv: a header naming the columns, then one match per line. Columns xl,
// yl (left) and xr, yr (right) are required, in any order; other columns
// (an id, a score) are allowed and ignored. Pixels are raw camera pixels,
// distortion included (not rectified), (0, 0) the centre of the top-left
// pixel. Blank lines and lines starting with '#' are skipped.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>

#include "strand/cli/commands.hpp"
#include "strand/error.hpp"
#include "strand/geometry/calibration_plausibility.hpp"
#include "strand/geometry/camera_model.hpp"
#include "strand/geometry/rig_io.hpp"
#include "strand/geometry/triangulation.hpp"
#include "strand/io/checked_file.hpp"
#include "strand/io/distinct_paths.hpp"
#include "strand/io/json.hpp"

namespace strand::cli {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

struct TriangulateArgs {
  std::string rig, points, out;
  bool json = false;
};

struct Match {
  int line = 0;  // 1-based line of the CSV, for messages
  Eigen::Vector2d left, right;
};

std::vector<std::string> splitFields(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  std::string field;
  while (std::getline(ss, field, ',')) {
    const auto b = field.find_first_not_of(" \t\r"), e = field.find_last_not_of(" \t\r");
    out.push_back(b == std::string::npos ? "" : field.substr(b, e - b + 1));
  }
  if (!line.empty() && line.back() == ',') out.push_back("");
  return out;
}

bool isSkipped(const std::string& line) {
  const auto b = line.find_first_not_of(" \t\r");
  return b == std::string::npos || line[b] == '#';
}

// Reads the matches; any malformed line is InvalidArgument naming the file and line.
std::vector<Match> readMatches(const std::string& path) {
  std::istringstream in(io::readTextFile(path, "a points CSV"));
  std::string line;
  int number = 0;
  std::vector<std::string> header;
  while (std::getline(in, line)) {
    ++number;
    if (isSkipped(line)) continue;
    header = splitFields(line);
    break;
  }
  require(!header.empty(), ErrorCode::InvalidArgument, path, "empty file: expected a header xl,yl,xr,yr");
  const auto where = [&](int n) { return path + ":" + std::to_string(n); };
  std::map<std::string, std::size_t> column;
  for (std::size_t i = 0; i < header.size(); ++i) column[header[i]] = i;
  const char* names[4] = {"xl", "yl", "xr", "yr"};
  std::size_t index[4];
  for (int k = 0; k < 4; ++k) {
    const auto it = column.find(names[k]);
    require(
        it != column.end(), ErrorCode::InvalidArgument, where(number),
        std::string("header has no column '") + names[k] + "' (expected xl,yl,xr,yr, got '" + line + "')");
    index[k] = it->second;
  }
  std::vector<Match> out;
  while (std::getline(in, line)) {
    ++number;
    if (isSkipped(line)) continue;
    const auto fields = splitFields(line);
    require(fields.size() == header.size(), ErrorCode::InvalidArgument, where(number),
            std::to_string(fields.size()) + " columns, but the header has " + std::to_string(header.size()));
    double v[4];
    for (int k = 0; k < 4; ++k) {
      const std::string& f = fields[index[k]];
      char* end = nullptr;
      v[k] = f.empty() ? NAN : std::strtod(f.c_str(), &end);
      require(!f.empty() && end == f.c_str() + f.size() && std::isfinite(v[k]), ErrorCode::InvalidArgument,
              where(number), std::string("column ") + names[k] + ": '" + f + "' is not a finite number");
    }
    out.push_back({number, {v[0], v[1]}, {v[2], v[3]}});
  }
  require(!out.empty(), ErrorCode::InvalidArgument, path, "no points after the header");
  return out;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

int runTriangulate(const TriangulateArgs& args) {
  io::requireDistinctOutputs({{"--rig", args.rig}, {"--points", args.points}}, {{"--out", args.out}});
  const geometry::StereoRig rig = geometry::readRig(args.rig);
  for (const std::string& w : geometry::implausibleRig(rig))
    std::fprintf(stderr, "strand: warning: implausible calibration in %s: %s\n", args.rig.c_str(), w.c_str());
  const std::vector<Match> matches = readMatches(args.points);
  const geometry::View views[2] = {geometry::leftView(rig), geometry::rightView(rig)};
  std::ostringstream out;  // written at once, atomically, when complete
  out << "x_mm,y_mm,z_mm,residual_left_px,residual_right_px,ray_angle_deg\n";
  std::vector<double> resL, resR;
  for (const Match& m : matches) {
    geometry::TriangulatedPoint p;
    try {
      p = geometry::triangulate(rig, m.left, m.right);
    } catch (const Error& e) {
      // A point behind a camera or parallel rays: a false match on this line.
      throw Error(ErrorCode::InvalidArgument, args.points + ":" + std::to_string(m.line), e.what());
    }
    const double rl = (geometry::projectPixel(views[0], p.X) - m.left).norm();
    const double rr = (geometry::projectPixel(views[1], p.X) - m.right).norm();
    resL.push_back(rl);
    resR.push_back(rr);
    char buf[256];
    std::snprintf(buf, sizeof buf, "%.6f,%.6f,%.6f,%.6f,%.6f,%.6f\n", p.X.x(), p.X.y(), p.X.z(), rl, rr,
                  p.rayAngle / kDeg);
    out << buf;
  }
  io::writeFileChecked(args.out, out.str());
  const double medL = median(resL), medR = median(resR);
  const double maxL = *std::max_element(resL.begin(), resL.end());
  const double maxR = *std::max_element(resR.begin(), resR.end());
  if (args.json) {
    io::Json j;
    j["rig"] = args.rig;
    j["points"] = args.points;
    j["out"] = args.out;
    j["count"] = matches.size();
    j["residual_left_px"] = {{"median", medL}, {"max", maxL}};
    j["residual_right_px"] = {{"median", medR}, {"max", maxR}};
    std::printf("%s\n", io::dumpJson(j).c_str());
  } else {
    std::printf("triangulate: %zu points from %s, left camera frame (mm)\n", matches.size(),
                args.points.c_str());
    std::printf("residual left: median %.3g px, max %.3g px; right: median %.3g px, max %.3g px\n", medL,
                maxL, medR, maxR);
    std::printf("wrote %s\n", args.out.c_str());
  }
  return 0;
}

}  // namespace

Command addTriangulate(CLI::App& strand) {
  CLI::App* app = strand.add_subcommand(
      "triangulate", "matched pixels of a calibrated rig to 3-D points (left camera frame, mm)");
  auto args = std::make_shared<TriangulateArgs>();
  addText(*app, "--rig", args->rig, "the calibrated rig (calibrate-stereo's FileStorage YAML)")
      ->type_name("rig.yml")
      ->required();
  addText(*app, "--points", args->points,
          "CSV with a header and columns xl,yl,xr,yr: raw (unrectified) pixels of each match")
      ->type_name("pts.csv")
      ->required();
  addText(*app, "--out", args->out,
          "CSV of x_mm,y_mm,z_mm,residual_left_px,residual_right_px,ray_angle_deg, one row per match")
      ->type_name("xyz.csv")
      ->required();
  app->add_flag("--json", args->json, "print the summary as one JSON object");
  return {app, [args] { return runTriangulate(*args); }};
}

}  // namespace strand::cli
