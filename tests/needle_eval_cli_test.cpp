// `strand eval-needle` (eval/needle_eval.hpp): Chen's Table 4.1 rows from
// a 3-frame track and truth whose errors are worked out by hand below, in
// text and --json; exit code 2 with a one-line error for bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <string>

#include "strand/io/json.hpp"
#include "support/cli_fixture.hpp"

namespace strand {
namespace {

// Truth tips (100,100), (110,105), (120,110) at 30, 31, 32 degrees.
const char* kTruth =
    R"({"frame":0,"t":0.0,"tip":[100,100],"entry":[60,20],"angle_deg":30,"length_px":90,"paused":false}
{"frame":1,"t":0.1,"tip":[110,105],"entry":[60,20],"angle_deg":31,"length_px":99,"paused":false}

{"frame":2,"t":0.2,"tip":[120,110],"entry":[60,20],"angle_deg":32,"length_px":108,"paused":false}
)";

// Per frame, fused / hough / flow / kinematics (tip error px, angle error deg):
//   frame 0: fused (3,4) -> 5 px, 32 -> 2;  hough (0,3) -> 3 px, 29 -> 1;  flow not ok;
//            kinematics (0,20) -> 20 px, +1
//   frame 1: fused exact, 0 px, 0;           hough not ok;                  flow not ok; kinematics 20 px, +1
//   frame 2: fused (-6,8) -> 10 px, 28 -> 4; hough (4,3) -> 5 px, 35 -> 3;  flow exact tip, -178 -> 150
//            (wrapped); kinematics 20 px, +1
// At 0.1 mm/px: fused tip 0.5, 0, 1.0 mm -> 0.5 ± 0.5 (sample sd), angle 2 ± 2; hough tip 0.3, 0.5 ->
// 0.4 ± 0.1414, angle 1, 3 -> 2 ± 1.414, dropout 1/3; flow tip 0 ± 0, angle 150 ± 0, dropout 2/3;
// kinematics tip 2 ± 0, angle 1 ± 0, dropout 0.
const char* kTrack =
    R"({"frame":0,"t":0.0,"tip":[103,104],"entry":[60,20],"angle_deg":32,"length_px":90,"ok":true,"detectors":{"hough":{"tip":[100,103],"entry":[60,20],"angle_deg":29,"confidence":0.8,"ok":true},"flow":{"tip":null,"entry":null,"angle_deg":null,"confidence":0,"ok":false},"kinematics":{"tip":[100,120],"entry":[60,20],"angle_deg":31,"confidence":1,"ok":true}}}
{"frame":1,"t":0.1,"tip":[110,105],"entry":[60,20],"angle_deg":31,"length_px":99,"ok":true,"detectors":{"hough":{"tip":null,"entry":null,"angle_deg":null,"confidence":0,"ok":false},"flow":{"ok":false},"kinematics":{"tip":[110,125],"entry":[60,20],"angle_deg":32,"confidence":1,"ok":true}}}
{"frame":2,"t":0.2,"tip":[114,118],"entry":[60,20],"angle_deg":28,"length_px":108,"ok":true,"detectors":{"hough":{"tip":[124,113],"entry":[60,20],"angle_deg":35,"confidence":0.7,"ok":true},"flow":{"tip":[120,110],"entry":[60,20],"angle_deg":-178,"confidence":0.2,"ok":true},"kinematics":{"tip":[120,130],"entry":[60,20],"angle_deg":33,"confidence":1,"ok":true}}}
)";

class EvalNeedleCli : public test::CliFixture {
 protected:
  EvalNeedleCli() : CliFixture("strand_eval_needle_") {}
  std::string write(const std::string& name, const std::string& text) const {
    std::ofstream(path(name)) << text;
    return path(name);
  }
  std::string args(const std::string& track, const std::string& truth,
                   const std::string& pitch = "0.1") const {
    return "eval-needle --track " + track + " --truth " + truth + " --pixel-pitch " + pitch;
  }
};

TEST_F(EvalNeedleCli, JsonRowsMatchTheHandComputation) {
  const test::CliRun r = run(args(write("track.jsonl", kTrack), write("truth.jsonl", kTruth)) + " --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const io::Json j = io::Json::parse(r.out);
  EXPECT_EQ(j["frames"], 3);
  EXPECT_DOUBLE_EQ(j["pixel_pitch_mm"].get<double>(), 0.1);
  const io::Json& e = j["estimators"];
  // Table 4.1's order: fused, then the detectors present (no ransac here).
  std::vector<std::string> names;
  for (const auto& [name, row] : e.items()) names.push_back(name);
  EXPECT_EQ(names, (std::vector<std::string>{"fused", "hough", "flow", "kinematics"}));
  const auto expectRow = [&](const char* name, double tipMean, double tipSd, double angleMean, double angleSd,
                             double dropout, int ok) {
    SCOPED_TRACE(name);
    const io::Json& row = e.at(name);
    EXPECT_NEAR(row["tip_error_mm"]["mean"].get<double>(), tipMean, 1e-9);
    EXPECT_NEAR(row["tip_error_mm"]["sd"].get<double>(), tipSd, 1e-9);
    EXPECT_NEAR(row["angle_error_deg"]["mean"].get<double>(), angleMean, 1e-9);
    EXPECT_NEAR(row["angle_error_deg"]["sd"].get<double>(), angleSd, 1e-9);
    EXPECT_NEAR(row["dropout_percent"].get<double>(), dropout, 1e-9);
    EXPECT_EQ(row["frames"], 3);
    EXPECT_EQ(row["ok_frames"], ok);
  };
  expectRow("fused", 0.5, 0.5, 2.0, 2.0, 0.0, 3);
  expectRow("hough", 0.4, std::sqrt(0.02), 2.0, std::sqrt(2.0), 100.0 / 3, 2);
  expectRow("flow", 0.0, 0.0, 150.0, 0.0, 200.0 / 3, 1);
  expectRow("kinematics", 2.0, 0.0, 1.0, 0.0, 0.0, 3);
}

TEST_F(EvalNeedleCli, TextTableHasOneRowPerEstimator) {
  const test::CliRun r = run(args(write("track.jsonl", kTrack), write("truth.jsonl", kTruth)));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("3 frames, pixel pitch 0.1 mm"), std::string::npos) << r.out;
  const auto rowOf = [&](const std::string& name) {
    const std::size_t at = r.out.find("\n" + name + " ");
    EXPECT_NE(at, std::string::npos) << name << "\n" << r.out;
    return at == std::string::npos ? std::string() : r.out.substr(at + 1, r.out.find('\n', at + 1) - at - 1);
  };
  const std::string hough = rowOf("hough");
  EXPECT_NE(hough.find("0.40 ± 0.14"), std::string::npos) << hough;
  EXPECT_NE(hough.find("2.00 ± 1.41"), std::string::npos) << hough;
  EXPECT_NE(hough.find("33.3%"), std::string::npos) << hough;
  EXPECT_NE(rowOf("fused").find("0.50 ± 0.50"), std::string::npos);
  EXPECT_NE(rowOf("flow").find("150.00 ± 0.00"), std::string::npos);
  EXPECT_NE(rowOf("kinematics").find("0.0%"), std::string::npos);
  EXPECT_EQ(r.out.find("ransac"), std::string::npos);
}

TEST_F(EvalNeedleCli, NoOkFrameGivesADash) {
  const std::string track =
      write("track.jsonl", R"({"frame":1,"ok":false,"detectors":{"flow":{"ok":false}}})");
  const test::CliRun r = run(args(track, write("truth.jsonl", kTruth)));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("100.0%"), std::string::npos) << r.out;
  const test::CliRun j = run(args(track, path("truth.jsonl")) + " --json");
  ASSERT_EQ(j.code, 0) << j.err;
  EXPECT_TRUE(io::Json::parse(j.out)["estimators"]["flow"]["tip_error_mm"]["mean"].is_null());
}

TEST_F(EvalNeedleCli, BadInputIsExitTwoWithOneLine) {
  const std::string truth = write("truth.jsonl", kTruth), track = write("track.jsonl", kTrack);
  expectBadInput(args(track, truth, "0"), "--pixel-pitch");
  expectBadInput(args(track, truth, "-0.1"), "must be > 0");
  expectBadInput("eval-needle --track " + track + " --truth " + truth, "--pixel-pitch");
  expectBadInput("eval-needle --truth " + truth + " --pixel-pitch 0.1", "--track");
  // Frame 3 is not in the truth.
  const std::string longer = write(
      "longer.jsonl", std::string(kTrack) + R"({"frame":3,"tip":[1,2],"angle_deg":3,"ok":true})" + "\n");
  expectBadInput(args(longer, truth), "track frame 3 (line 4) has no truth");
  const std::string broken =
      write("broken.jsonl", std::string(R"({"frame":0,"ok":false})") + "\n{\"frame\":1,\n");
  expectBadInput(args(broken, truth), "line 2: not valid JSON");
  expectBadInput(args(track, write("brokentruth.jsonl", "[1,2]\n")), "line 1: not a JSON object");
  expectBadInput(args(write("empty.jsonl", ""), truth), "empty");
  expectBadInput(args(track, write("blank.jsonl", "\n  \n")), "empty");
  expectBadInput(args(write("nook.jsonl", R"({"frame":0,"tip":[1,2],"angle_deg":3})"), truth),
                 "line 1: missing field 'ok'");
  expectBadInput(
      args(write("notip.jsonl", R"({"frame":0,"ok":false,"detectors":{"hough":{"ok":true}}})"), truth),
      "missing field 'detectors.hough.tip'");
  expectBadInput(
      args(write("dup.jsonl", std::string(R"({"frame":0,"ok":false})") + "\n" + R"({"frame":0,"ok":false})"),
           truth),
      "line 2: frame 0 repeated");
  expectBadInput(args(track, path("missing.jsonl")), "missing.jsonl");
}

}  // namespace
}  // namespace strand
