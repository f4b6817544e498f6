// `strand track-needle` on a small synth-needle sequence: the JSONL track
// that eval-needle reads, the published states, the overlay, and exit code
// 2 with a one-line error for each bad input of issue 10 §5.
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <sstream>
#include <string>

#include "strand/io/json.hpp"
#include "support/cli_fixture.hpp"

namespace strand {
namespace {

class TrackNeedleCli : public test::CliFixture {
 protected:
  TrackNeedleCli() : CliFixture("strand_track_needle_") {}
  void SetUp() override {
    CliFixture::SetUp();
    const test::CliRun r =
        run("synth-needle --out " + path("seq") + " --frames 10 --size 128x128 --fps 15 --quiet");
    ASSERT_EQ(r.code, 0) << r.err;
  }
  std::string read(const std::string& name) const {
    std::ifstream in(path(name));
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  }
  std::string write(const std::string& name, const std::string& text) const {
    std::ofstream(path(name)) << text;
    return path(name);
  }
  // Hough and kinematics only: quick, and no backend needed.
  std::string args(const std::string& kinematics = "seq/kinematics.csv",
                   const std::string& calibration = "seq/calibration_nominal.yml",
                   const std::string& frames = "seq/frames") const {
    const auto at = [&](const std::string& p) { return p.front() == '/' ? p : path(p); };
    return "track-needle --frames " + at(frames) + " --fps 15 --kinematics " + at(kinematics) +
           " --calibration " + at(calibration) + " --out " + path("track.jsonl") +
           " --detectors hough,kinematics --quiet";
  }
  // The kinematics CSV with `edit` applied to its lines (0 = the header).
  std::string editedKinematics(const std::function<void(std::vector<std::string>&)>& edit) const {
    std::vector<std::string> lines;
    std::stringstream ss(read("seq/kinematics.csv"));
    for (std::string line; std::getline(ss, line);) lines.push_back(line);
    edit(lines);
    std::string text;
    for (const std::string& l : lines) text += l + "\n";
    return write("kin_edited.csv", text);
  }
};

TEST_F(TrackNeedleCli, WritesATrackThatEvalNeedleReads) {
  const test::CliRun r = run(args() + " --published " + path("pub.jsonl") + " --overlay " + path("overlay") +
                             " --pixel-pitch 0.1");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("10 frames"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("hough"), std::string::npos) << r.out;
  const auto lines = test::nonEmptyLines(read("track.jsonl"));
  ASSERT_EQ(lines.size(), 10u);
  const io::Json first = io::Json::parse(lines.front()), last = io::Json::parse(lines.back());
  EXPECT_EQ(last["frame"], 9);
  EXPECT_NEAR(last["t"].get<double>(), 9 / 15.0, 1e-9);
  EXPECT_TRUE(last["ok"].get<bool>());
  for (const char* key :
       {"tip", "entry", "angle_deg", "length_px", "covariance", "detectors", "params", "ms"})
    EXPECT_TRUE(last.contains(key)) << key;
  EXPECT_EQ(last["covariance"]["tip"].size(), 2u);
  EXPECT_TRUE(last["detectors"].contains("hough"));
  EXPECT_TRUE(last["detectors"].contains("kinematics"));
  EXPECT_FALSE(last["detectors"].contains("flow"));
  for (const char* key : {"tip", "entry", "angle_deg", "confidence", "ok"})
    EXPECT_TRUE(last["detectors"]["kinematics"].contains(key)) << key;
  for (const char* field : {"p_l", "l_off", "p_theta", "theta_off", "x_scale", "y_scale", "x_off", "y_off"})
    EXPECT_TRUE(last["params"].contains(field)) << field;
  EXPECT_TRUE(first["ms"].contains("total"));
  // 100 Hz between the first and the last frame (0.6 s).
  const auto published = test::nonEmptyLines(read("pub.jsonl"));
  EXPECT_NEAR(static_cast<double>(published.size()), 60.0, 2.0);
  EXPECT_EQ(test::filesIn(path("overlay"), ".png"), 10u);

  const test::CliRun e = run("eval-needle --track " + path("track.jsonl") + " --truth " +
                             path("seq/truth.jsonl") + " --pixel-pitch 0.1 --json");
  ASSERT_EQ(e.code, 0) << e.err;
  const io::Json ev = io::Json::parse(e.out);
  EXPECT_EQ(ev["frames"], 10);
  ASSERT_TRUE(ev["estimators"].contains("fused"));
  EXPECT_EQ(ev["estimators"]["fused"]["dropout_percent"], 0.0);
  EXPECT_TRUE(ev["estimators"].contains("hough"));
}

TEST_F(TrackNeedleCli, JsonSummaryCountsPerDetector) {
  const test::CliRun r = run(args() + " --json --no-online-correction");
  ASSERT_EQ(r.code, 0) << r.err;
  const io::Json j = io::Json::parse(r.out);
  EXPECT_EQ(j["frames"], 10);
  EXPECT_EQ(j["corrections"], 0);
  EXPECT_TRUE(j["detectors"].contains("hough"));
  EXPECT_EQ(j["detectors"]["kinematics"]["dropout_percent"], 0.0);
  EXPECT_TRUE(j.contains("too_old"));
}

TEST_F(TrackNeedleCli, KinematicsMissingAColumn) {
  const std::string kin = editedKinematics([](std::vector<std::string>& lines) {
    for (std::string& l : lines) l = l.substr(0, l.rfind(','));
  });
  expectBadInput(args(kin), "angle_deg");
}

TEST_F(TrackNeedleCli, KinematicsUnsorted) {
  const std::string kin =
      editedKinematics([](std::vector<std::string>& lines) { std::swap(lines[3], lines[4]); });
  expectBadInput(args(kin), "not increasing");
}

TEST_F(TrackNeedleCli, KinematicsNaN) {
  const std::string kin = editedKinematics(
      [](std::vector<std::string>& lines) { lines[5] = lines[5].substr(0, lines[5].rfind(',')) + ",nan"; });
  expectBadInput(args(kin), "not finite");
}

TEST_F(TrackNeedleCli, KinematicsThatDoNotOverlapTheFrames) {
  const std::string kin = editedKinematics([](std::vector<std::string>& lines) {
    for (std::size_t i = 1; i < lines.size(); ++i) {
      std::stringstream ss(lines[i]);
      std::string capture, arrival, rest;
      std::getline(ss, capture, ',');
      std::getline(ss, arrival, ',');
      std::getline(ss, rest);
      lines[i] = std::to_string(std::stod(capture) + 100) + "," + std::to_string(std::stod(arrival) + 100) +
                 "," + rest;
    }
  });
  expectBadInput(args(kin), "does not overlap");
}

TEST_F(TrackNeedleCli, CalibrationMissingAField) {
  std::string yml = read("seq/calibration_nominal.yml");
  const std::size_t at = yml.find("y_off");
  ASSERT_NE(at, std::string::npos);
  yml.erase(at, yml.find('\n', at) - at + 1);
  expectBadInput(args("seq/kinematics.csv", write("bad.yml", yml)), "y_off");
}

TEST_F(TrackNeedleCli, FramesOfDifferentSizes) {
  std::filesystem::create_directories(path("mixed"));
  cv::imwrite(path("mixed/0.png"), cv::Mat(128, 128, CV_8UC1, cv::Scalar(40)));
  cv::imwrite(path("mixed/1.png"), cv::Mat(96, 128, CV_8UC1, cv::Scalar(40)));
  expectBadInput(args("seq/kinematics.csv", "seq/calibration_nominal.yml", "mixed"), "96");
}

TEST_F(TrackNeedleCli, TimestampsGiveTheFrameTimes) {
  std::string ts = "frame,t\n";
  for (int i = 0; i < 10; ++i) ts += std::to_string(i) + "," + std::to_string(0.05 + i * 0.06) + "\n";
  std::string a = args();
  a.replace(a.find(" --fps 15"), 9, " --timestamps " + write("ts.csv", ts));
  const test::CliRun r = run(a);
  ASSERT_EQ(r.code, 0) << r.err;
  const auto lines = test::nonEmptyLines(read("track.jsonl"));
  ASSERT_EQ(lines.size(), 10u);
  EXPECT_NEAR(io::Json::parse(lines[9])["t"].get<double>(), 0.05 + 9 * 0.06, 1e-9);
  expectBadInput(args() + " --timestamps " + path("ts.csv"), "--timestamps");
  write("short.csv", "t\n0\n0.1\n");
  a.replace(a.find("ts.csv"), 6, "short.csv");
  expectBadInput(a, "fewer than the frames");
}

// Issue 13's trackers under faults, through the command line: with
// --tolerate-faults a NaN kinematics row and frame times that repeat, go
// back, jump or are NaN are reported per frame and in the summary.
TEST_F(TrackNeedleCli, ToleratedFaultsAreReportedPerFrame) {
  const std::string kin = editedKinematics(
      [](std::vector<std::string>& lines) { lines[5] = lines[5].substr(0, lines[5].rfind(',')) + ",nan"; });
  // Frames 0-3 in order, 4 repeats 3, 5 goes back, 6 is NaN, then a jump of three frames.
  std::string ts = "t\n";
  for (const double t : {0.0, 1.0, 2.0, 3.0, 3.0, 2.5, -1.0, 7.0, 8.0, 9.0})
    ts += t < 0 ? std::string("nan\n") : std::to_string(t / 15.0) + "\n";
  std::string a = args(kin);
  a.replace(a.find(" --fps 15"), 9, " --timestamps " + write("faulty_ts.csv", ts));
  expectBadInput(a, "not finite");  // refused without the flag
  const test::CliRun r = run(a + " --tolerate-faults --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto lines = test::nonEmptyLines(read("track.jsonl"));
  ASSERT_EQ(lines.size(), 10u);
  std::vector<std::vector<std::string>> faults;
  for (const std::string& l : lines) {
    const io::Json j = io::Json::parse(l);
    EXPECT_TRUE(j["ok"].get<bool>()) << l.substr(0, 80);
    faults.push_back(j["faults"].get<std::vector<std::string>>());
  }
  // The NaN row (line 5 of the CSV, the 4th row, captured before frame 1 at 15 fps and 100 Hz).
  int nanFrame = -1;
  for (int f = 0; f < 10; ++f)
    if (std::find(faults[f].begin(), faults[f].end(), "kinematics_not_finite") != faults[f].end())
      nanFrame = f;
  EXPECT_GE(nanFrame, 0);
  EXPECT_EQ(faults[4], std::vector<std::string>{"timestamp_duplicated"});
  EXPECT_EQ(faults[5], std::vector<std::string>{"timestamp_out_of_order"});
  EXPECT_EQ(faults[6], std::vector<std::string>{"timestamp_not_finite"});
  EXPECT_EQ(faults[7], std::vector<std::string>{"frames_dropped"});
  EXPECT_EQ(io::Json::parse(lines[7])["dropped_before"], 3);
  EXPECT_TRUE(faults[8].empty() && faults[9].empty());
  const io::Json summary = io::Json::parse(r.out);
  EXPECT_EQ(summary["skipped_frames"], 3);
  EXPECT_EQ(summary["dropped_frames"], 3);
  EXPECT_EQ(summary["bad_kinematics_rows"], 1);
  EXPECT_EQ(summary["faults"]["timestamp_duplicated"], 1);
}

TEST_F(TrackNeedleCli, KinematicsThatStopEarlyAreReportedStale) {
  // Only the rows up to 0.05 s: held for 0.5 s, so the last frame (0.6 s) has none.
  const std::string kin = editedKinematics([](std::vector<std::string>& lines) {
    std::vector<std::string> kept{lines[0]};
    for (std::size_t i = 1; i < lines.size(); ++i)
      if (std::stod(lines[i].substr(0, lines[i].find(','))) <= 0.05) kept.push_back(lines[i]);
    lines = kept;
  });
  const test::CliRun r = run(args(kin) + " --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto lines = test::nonEmptyLines(read("track.jsonl"));
  ASSERT_EQ(lines.size(), 10u);
  const io::Json last = io::Json::parse(lines[9]), first = io::Json::parse(lines[0]);
  EXPECT_EQ(last["faults"], io::Json::array({"kinematics_stale"}));
  EXPECT_FALSE(last["detectors"]["kinematics"]["ok"].get<bool>());
  EXPECT_TRUE(last["ok"].get<bool>());
  EXPECT_TRUE(first["faults"].empty());
  EXPECT_GE(io::Json::parse(r.out)["faults"]["kinematics_stale"].get<int>(), 1);
}

TEST_F(TrackNeedleCli, PixelPitchNotPositive) {
  expectBadInput(args() + " --pixel-pitch 0", "--pixel-pitch");
  expectBadInput(args() + " --pixel-pitch=-0.1", "--pixel-pitch");
}

TEST_F(TrackNeedleCli, UnknownDetector) {
  expectBadInput(args() + " --detectors hough,sonar", "sonar");
}

}  // namespace
}  // namespace strand
