// strand track-thread and strand eval-thread on a synth-thread scene, and
// the bad inputs of issue 9 section 6: a rig that does not match the
// images, left and right streams of different lengths or sizes, a seed
// outside the image or on no ridge, an empty glob, an unreadable video.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "strand/io/json.hpp"
#include "support/cli_fixture.hpp"
#include "support/test_support.hpp"

namespace {

namespace fs = std::filesystem;

class TrackThreadCli : public strand::test::CliFixture {
 protected:
  TrackThreadCli() : CliFixture("strand_track_thread_") {}
  // A small pulled scene: 4 frames of 320x240, a 1.5 mm thread.
  void synth(const std::string& dir, const std::string& size = "320x240", int frames = 4) {
    const strand::test::CliRun r = run("synth-thread pulled --quiet --out " + path(dir) + " --frames " +
                                       std::to_string(frames) + " --size " + size + " --diameter 1.5");
    ASSERT_EQ(r.code, 0) << r.err;
  }
  std::string streams(const std::string& dir) const {
    return "--rig " + path(dir + "/rig.yml") + " --left '" + path(dir + "/left/*.png") + "' --right '" +
           path(dir + "/right/*.png") + "'";
  }
};

TEST_F(TrackThreadCli, TracksAndEvaluatesASynthScene) {
  synth("s");
  const strand::test::CliRun r = run("track-thread " + streams("s") + " --out " + path("track.jsonl") +
                                     " --quiet --overlay " + path("ov"));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("track-thread: 4 frames"), std::string::npos) << r.out;
  std::ifstream in(path("track.jsonl"));
  std::string line;
  int records = 0;
  while (std::getline(in, line)) {
    const strand::io::Json j = strand::io::Json::parse(line);
    for (const char* key : {"frame", "ok", "iterations", "residual_px", "ms"})
      EXPECT_TRUE(j.contains(key)) << key;
    if (j["ok"].get<bool>()) {
      for (const char* key : {"length_mm", "points_mm", "control_points_mm", "knots", "degree"})
        EXPECT_TRUE(j.contains(key)) << key;
      EXPECT_EQ(j["degree"].get<int>(), 3);
      EXPECT_EQ(j["knots"].size(), j["control_points_mm"].size() + 4);
    }
    ++records;
  }
  EXPECT_EQ(records, 4);
  EXPECT_EQ(strand::test::filesIn(path("ov/left"), ".png"), 4u);
  EXPECT_EQ(strand::test::filesIn(path("ov/right"), ".png"), 4u);
  const strand::test::CliRun e =
      run("eval-thread --json --track " + path("track.jsonl") + " --truth " + path("s/truth.jsonl"));
  ASSERT_EQ(e.code, 0) << e.err;
  const strand::io::Json j = strand::io::Json::parse(e.out);
  EXPECT_EQ(j["frames"].get<int>(), 4);
  EXPECT_EQ(j["per_frame"].size(), 4u);
  std::printf("eval-thread: %s\n", e.out.c_str());
  const strand::test::CliRun text =
      run("eval-thread --track " + path("track.jsonl") + " --truth " + path("s/truth.jsonl"));
  ASSERT_EQ(text.code, 0) << text.err;
  EXPECT_NE(text.out.find("overall: 4 frames"), std::string::npos) << text.out;
}

TEST_F(TrackThreadCli, BadInput) {
  synth("s");
  synth("small", "160x120", 4);
  const std::string out = " --out " + path("t.jsonl") + " --quiet";
  // The rig of 320x240 images with 160x120 images.
  expectBadInput("track-thread --rig " + path("s/rig.yml") + " --left '" + path("small/left/*.png") +
                     "' --right '" + path("small/right/*.png") + "'" + out,
                 "160x120");
  // Left and right of different sizes.
  expectBadInput("track-thread --rig " + path("s/rig.yml") + " --left '" + path("s/left/*.png") +
                     "' --right '" + path("small/right/*.png") + "'" + out,
                 "size");
  // Different lengths.
  fs::create_directories(path("short"));
  for (int i = 0; i < 3; ++i) {
    const std::string name = "frame_00000" + std::to_string(i) + "_right.png";
    fs::copy_file(path("s/right/" + name), path("short/" + name));
  }
  expectBadInput("track-thread --rig " + path("s/rig.yml") + " --left '" + path("s/left/*.png") +
                     "' --right '" + path("short/*.png") + "'" + out,
                 "length");
  // A seed outside the image, and one on no ridge (a corner of the tissue).
  expectBadInput("track-thread " + streams("s") + out + " --seed 400,10", "--seed");
  expectBadInput("track-thread " + streams("s") + out + " --seed 2,2", "seed");
  expectBadInput("track-thread " + streams("s") + out + " --seed 2", "--seed");
  // An empty glob, an unreadable video.
  expectBadInput("track-thread --rig " + path("s/rig.yml") + " --left '" + path("s/left/*.jpg") +
                     "' --right '" + path("s/right/*.png") + "'" + out,
                 "*.jpg");
  {
    std::ofstream junk(path("junk.avi"));
    junk << "not a video";
  }
  expectBadInput("track-thread --rig " + path("s/rig.yml") + " --left " + path("junk.avi") + " --right " +
                     path("junk.avi") + out,
                 "junk.avi");
  EXPECT_FALSE(fs::exists(path("t.jsonl"))) << "no track written for bad input";
  // eval-thread: a missing track, and a track of another sequence.
  expectBadInput("eval-thread --track " + path("none.jsonl") + " --truth " + path("s/truth.jsonl"),
                 "none.jsonl");
  {
    std::ofstream other(path("other.jsonl"));
    other << "{\"frame\": 99, \"ok\": false}\n";
  }
  expectBadInput("eval-thread --track " + path("other.jsonl") + " --truth " + path("s/truth.jsonl"), "99");
}

}  // namespace
