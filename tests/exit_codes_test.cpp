// Exit codes (issue 13, items 6-8; docs/reliability.md): every bad input is
// exit 2 with one line on stderr, and exit 1 (an internal fault) arises only
// where docs/reliability.md lists it. The probe runs every command with
// broken paths and files in each of its file arguments; the listing test
// fails when a new exit-1 path appears in the sources until it is reviewed
// and added to the doc's table.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "strand/geometry/calibration_plausibility.hpp"
#include "strand/io/checked_file.hpp"
#include "support/cli_fixture.hpp"
#include "support/test_support.hpp"

namespace fs = std::filesystem;
using namespace strand;

namespace {

std::string readAll(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

const char* const kCamera =
    "%YAML:1.0\n---\nimage_width: 128\nimage_height: 96\ncamera_matrix: !!opencv-matrix\n  rows: 3\n  "
    "cols: 3\n  dt: d\n  data: [ 100., 0., 64., 0., 100., 48., 0., 0., 1. ]\ndistortion_coefficients: "
    "!!opencv-matrix\n  rows: 1\n  cols: 5\n  dt: d\n  data: [ 0., 0., 0., 0., 0. ]\n";

class ExitCodes : public test::CliFixture {
 protected:
  ExitCodes() : CliFixture("strand_exit_codes_") {}
  void SetUp() override {
    CliFixture::SetUp();
    writeTwoNoisePngs();
  }
  void write(const std::string& name, const std::string& text) const {
    std::ofstream(path(name), std::ios::binary) << text;
  }
  // Exit 2, exactly one line, "strand: error: ..." mentioning `mention`.
  void expectOneLineBadInput(const std::string& args, const std::string& mention = "") const {
    const test::CliRun r = runBounded(args);
    const std::string shown = args.size() > 300 ? args.substr(0, 300) + "..." : args;
    EXPECT_EQ(r.code, 2) << shown << "\n" << r.err.substr(0, 2000);
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1)
        << shown << "\none line: " << r.err.substr(0, 2000);
    EXPECT_EQ(r.err.rfind("strand: error: ", 0), 0u) << shown << "\n" << r.err.substr(0, 2000);
    EXPECT_LT(r.err.size(), 1000u) << shown << ": the line buries its message";
    if (!mention.empty()) {
      EXPECT_NE(r.err.find(mention), std::string::npos)
          << shown << "\nshould mention '" << mention << "': " << r.err;
    }
  }
  // A file argument's bad values: names in the test's folder.
  std::vector<std::string> badFiles(bool fifo) const {
    // Empty, garbage and missing files, and /dev/null, are probed per reader
    // in bad_input_test and reliability_test; here the paths themselves.
    std::vector<std::string> bad{"loop.bad", std::string(5000, 'x') + ".bad", "dir.bad", deepPath_};
    if (fifo) bad.push_back("fifo.bad");
    return bad;
  }
  void makeBadFiles() {
    fs::create_symlink("loop2.bad", path("loop.bad"));
    fs::create_symlink("loop.bad", path("loop2.bad"));
    fs::create_directories(path("dir.bad"));
    ASSERT_EQ(::mkfifo(path("fifo.bad").c_str(), 0600), 0);
    // 5000 characters of folders: over PATH_MAX (4096), each name short.
    deepPath_.clear();
    while (deepPath_.size() < 5000) deepPath_ += "abcdefgh/";
    deepPath_ += "f.bad";
  }

  std::string deepPath_;
};

}  // namespace

// Every command, every file argument, every kind of broken path or file:
// exit 2 and one line. A FIFO is not given where a video or camera stream
// can be meant (it is handed to the video reader on purpose).
TEST_F(ExitCodes, EveryCommandsFileArgumentsGiveExit2AndOneLineForBrokenPaths) {
  makeBadFiles();
  const test::CliRun synth = runBounded("synth-needle --out sn --frames 4 --size 128x96 --quiet");
  ASSERT_EQ(synth.code, 0) << synth.err;
  const test::CliRun thread = runBounded("synth-thread pattern --out st --frames 1 --size 128x96 --quiet");
  ASSERT_EQ(thread.code, 0) << thread.err;
  write("p.csv", "xl,yl,xr,yr\n10,10,8,10\n");
  write("t.csv", "t\n0\n0.033\n0.066\n0.1\n");
  write("cam.yml", kCamera);
  const std::string track =
      "track-needle --frames sn/frames --kinematics sn/kinematics.csv --calibration "
      "sn/calibration_nominal.yml "
      "--out tr.jsonl --fps 30 --quiet --backend cpu";
  // {command with @ for the argument, whether a FIFO is a fair bad value}
  const std::vector<std::pair<std::string, bool>> slots{
      {"frangi @ o.tif --backend cpu", true},
      {"flow @ b.png o.flo --backend cpu", true},
      {"flow a.png @ o.flo --backend cpu", true},
      {"motion-segment @ b.png o.png --backend cpu", true},
      {"calibrate-mirror --image @ --camera cam.yml --grid 8x6 --spacing 30 --out m.yml", true},
      {"calibrate-mirror --image a.png --camera @ --grid 8x6 --spacing 30 --out m.yml", true},
      {"rectify --rig @ st/left o", true},
      {"triangulate --rig @ --points p.csv --out xyz.csv", true},
      {"triangulate --rig st/rig.yml --points @ --out xyz.csv", true},
      {"eval-needle --track @ --truth sn/truth.jsonl --pixel-pitch 0.1", true},
      {"eval-needle --track sn/truth.jsonl --truth @ --pixel-pitch 0.1", true},
      {"track-needle --frames sn/frames --kinematics @ --calibration sn/calibration_nominal.yml --out "
       "tr.jsonl "
       "--fps 30 --quiet --backend cpu",
       true},
      {"track-needle --frames sn/frames --kinematics sn/kinematics.csv --calibration @ --out tr.jsonl --fps "
       "30 "
       "--quiet --backend cpu",
       true},
      {track + " --timestamps @", true},
      {"calibrate-needle --frames sn/frames --kinematics @ --out c.yml --fps 30 --quiet", true},
      {"eval-flow --dataset @ --backend cpu", false},
      {"validate --input @ --backend cpu", false},
      {"bench frangi --input @ --backend cpu --frames 1", false},
      {"track-needle --frames @ --kinematics sn/kinematics.csv --calibration sn/calibration_nominal.yml "
       "--out "
       "tr.jsonl --fps 30 --quiet --backend cpu",
       false},
  };
  int cases = 0;
  for (const auto& [command, fifo] : slots) {
    for (const std::string& bad : badFiles(fifo)) {
      std::string args = command;
      args.replace(args.find('@'), 1, bad);
      expectOneLineBadInput(args);
      ++cases;
    }
  }
  // Outputs: a symlink loop, a long name, a folder, a missing folder.
  const std::vector<std::pair<std::string, std::string>> outputs{
      {"frangi a.png @ --backend cpu", ".tif"},
      {"flow a.png b.png @ --backend cpu", ".flo"},
      {"motion-segment a.png b.png @ --backend cpu", ".png"},
      {"triangulate --rig st/rig.yml --points p.csv --out @", ".csv"},
      {track.substr(0, track.find("--out")) + "--out @ --fps 30 --quiet --backend cpu", ".jsonl"}};
  for (const auto& [command, ext] : outputs) {
    fs::create_symlink("loopout2" + ext, path("loopout" + ext));
    fs::create_symlink("loopout" + ext, path("loopout2" + ext));
    fs::create_directories(path("dirout" + ext));
    for (const std::string& bad : {std::string("loopout"), std::string(5000, 'y'), std::string("dirout"),
                                   std::string("nosuchdir/o")}) {
      std::string args = command;
      args.replace(args.find('@'), 1, bad + ext);
      expectOneLineBadInput(args);
      ++cases;
    }
  }
  RecordProperty("cases", cases);
  std::printf("probed %d bad paths\n", cases);
}

TEST_F(ExitCodes, AHugeSizeIsRefusedBeforeAnythingIsAllocated) {
  // Was exit 1: OpenCV's "Failed to allocate 40000000000 bytes".
  expectOneLineBadInput("bench frangi --size 100000x100000 --backend cpu", "over the cap");
  expectOneLineBadInput("synth-needle --out sn --size 100000x100000 --frames 1 --quiet", "over the cap");
  expectOneLineBadInput("validate --size 100000x100000 --backend cpu", "over the cap");
  expectOneLineBadInput("bench frangi --size 300x200 --max-pixels 50000 --backend cpu", "--size 300x200");
}

TEST_F(ExitCodes, IntegersThatOpenCvWouldWrapAreRefused) {
  EXPECT_FALSE(io::findIntegerOutOfRange("a: 2147483647\nb: -2147483648\nc: 1.0000000000000000e+00\n"));
  EXPECT_FALSE(
      io::findIntegerOutOfRange("%YAML:1.0\nname: \"99999999999\" # 99999999999\nd: 0.99999999999\n"));
  const auto big = io::findIntegerOutOfRange("a: 1\nimage_width: 99999999999\n");
  ASSERT_TRUE(big);
  EXPECT_EQ(big->line, 2);
  EXPECT_EQ(big->text, "99999999999");
  EXPECT_TRUE(io::findIntegerOutOfRange("{\"w\": -2147483649}"));
  EXPECT_TRUE(io::findIntegerOutOfRange("<w>4294967424</w>"));

  const test::CliRun synth = runBounded("synth-thread pattern --out st --frames 1 --size 128x96 --quiet");
  ASSERT_EQ(synth.code, 0) << synth.err;
  std::string rig = readAll(path("st/rig.yml"));
  const auto at = rig.find("image_width: 128");
  ASSERT_NE(at, std::string::npos) << rig;
  write("p.csv", "xl,yl,xr,yr\n10,10,8,10\n");
  write("wrapped.yml", std::string(rig).replace(at, 16, "image_width: 99999999999"));
  // Was exit 0: the width wrapped to 1215752191 and triangulate wrote its CSV.
  expectOneLineBadInput("triangulate --rig wrapped.yml --points p.csv --out xyz.csv",
                        "does not fit in 32 bits");
  EXPECT_FALSE(fs::exists(path("xyz.csv")));
  write("huge.yml", std::string(rig).replace(at, 16, "image_width: 2000000000"));
  expectOneLineBadInput("triangulate --rig huge.yml --points p.csv --out xyz.csv", "over the cap");
}

TEST_F(ExitCodes, EmptyOrOddYamlKeysAreOneLineBadInput) {
  for (const std::string& text :
       {std::string("%YAML:1.0\n---\n: 3\n"), std::string("%YAML:1.0\n---\n\"\": 3\n"),
        std::string("%YAML:1.0\n---\n? : 3\n"), std::string("%YAML:1.0\n---\nimage_width:\n"),
        std::string("%YAML:1.0\n---\n:\n"), std::string("{\"\": 1}"),
        std::string("<?xml version=\"1.0\"?>\n<opencv_storage><></></opencv_storage>")}) {
    SCOPED_TRACE(text);
    write("k.yml", text);
    expectOneLineBadInput("calibrate-mirror --image a.png --camera k.yml --grid 8x6 --spacing 30 --out m.yml",
                          "k.yml");
  }
}

TEST_F(ExitCodes, LibraryMessagesAreFoldedIntoStrandsOneLine) {
  const std::string png = readAll(path("a.png"));
  write("cut.png", png.substr(0, png.size() / 3));
  write("header-only.png", png.substr(0, 60));
  write("cut.pgm", "P5\n128 96\n255\nabc");
  write("cut.bmp", "BM\x36\x30\x00\x00");
  write("bad.jpg", "\xff\xd8\xff\xe0garbage\xff\xd9");
  write("bad.tif", std::string("II*\x00\x08\x00\x00\x00\x00\x00", 10));
  write("cam.yml", kCamera);
  // {file, what the folded line should hold}: libpng, OpenCV's own imread_
  // lines, libjpeg.
  const std::vector<std::pair<std::string, std::string>> files{{"cut.png", "libpng error"},
                                                               {"header-only.png", "libpng error"},
                                                               {"cut.pgm", "Unexpected end"},
                                                               {"cut.bmp", ""},
                                                               {"bad.jpg", ""},
                                                               {"bad.tif", ""}};
  for (const auto& [file, said] : files) {
    SCOPED_TRACE(file);
    expectOneLineBadInput("frangi " + file + " o.tif --backend cpu", said.empty() ? file : said);
    expectOneLineBadInput("flow a.png " + file + " o.flo --backend cpu", file);
    expectOneLineBadInput(
        "calibrate-mirror --image " + file + " --camera cam.yml --grid 8x6 --spacing 30 --out m.yml", "");
  }
  // A folder of frames with a broken one: the sequence reader folds too.
  fs::create_directories(path("seq"));
  fs::copy_file(path("a.png"), path("seq/f0.png"));
  fs::copy_file(path("cut.png"), path("seq/f1.png"));
  expectOneLineBadInput("frangi seq outdir --backend cpu", "libpng error");
}

TEST_F(ExitCodes, EvalFlowWithNoValidGroundTruthPixelIsRefused) {
  // A Sintel-shaped dataset whose truth is all "unknown" (> 1e9).
  fs::create_directories(path("ds/sintel/s/gt"));
  fs::copy_file(path("a.png"), path("ds/sintel/s/frame_0002.png"));
  fs::copy_file(path("b.png"), path("ds/sintel/s/frame_0003.png"));
  std::string flo = "PIEH";
  const std::int32_t w = 128, h = 96;
  flo.append(reinterpret_cast<const char*>(&w), 4).append(reinterpret_cast<const char*>(&h), 4);
  const float unknown = 1e10f;
  for (int i = 0; i < w * h * 2; ++i) flo.append(reinterpret_cast<const char*>(&unknown), 4);
  write("ds/sintel/s/gt/frame_0002.flo", flo);
  // Was exit 0 with "EPE 0.000 ... 0 pixels".
  expectOneLineBadInput("eval-flow --dataset ds --backend cpu --levels 1 --outer 1 --inner 1 --solver 1",
                        "no valid pixel");
}

TEST_F(ExitCodes, AbsurdMirrorStartIsRefusedUpFront) {
  write("cam.yml", kCamera);
  expectOneLineBadInput(
      "calibrate-mirror --image a.png --camera cam.yml --grid 8x6 --spacing 30 --out m.yml "
      "--nominal-distance 1e30",
      "--nominal-distance");
  expectOneLineBadInput(
      "calibrate-mirror --image a.png --camera cam.yml --grid 8x6 --spacing 30 --out m.yml "
      "--nominal-distance 11",
      "(0, 10] metres");
  EXPECT_FALSE(fs::exists(path("m.yml")));
}

TEST(MirrorPlausibility, AConvergedButAbsurdMirrorIsFlaggedAndARealOneIsNot) {
  geometry::MirrorCalibration c;
  c.distance = 4.7e120;  // the issue's "converged" result
  c.rmsDirect = 0.3;
  c.rmsMirror = 256;
  const auto absurd = geometry::implausibleMirror(c, 400);
  ASSERT_EQ(absurd.size(), 2u);
  EXPECT_NE(absurd[0].find("farther than the mirrored pattern"), std::string::npos) << absurd[0];
  EXPECT_NE(absurd[1].find("mirror residual 256"), std::string::npos) << absurd[1];
  c.distance = 150;
  c.rmsMirror = 0.4;
  EXPECT_TRUE(geometry::implausibleMirror(c, 400).empty());
  c.distance = -1;
  EXPECT_EQ(geometry::implausibleMirror(c, 400).size(), 1u);
}

// The exit-1 paths: every place in the engine and the host libraries that
// raises ErrorCode::Internal, DeviceFailure or CompileFailure (the codes the
// command line maps to exit 1), and the command line's catch-all for
// exceptions that are not strand::Error. The list must equal the table in
// docs/reliability.md ("Exit-1 paths"): a new one fails here until it is
// reviewed and listed.
TEST(ExitOnePaths, EveryExitOnePathInTheSourcesIsListedInTheDocs) {
  const char* src = std::getenv("STRAND_SOURCE_DIR");
  ASSERT_NE(src, nullptr);
  const fs::path root(src);
  const std::regex raise(R"(ErrorCode::(Internal|DeviceFailure|CompileFailure)\b)");
  std::map<std::string, int> found;
  for (const char* top : {"engine", "host"}) {
    for (const auto& e : fs::recursive_directory_iterator(root / top)) {
      const std::string ext = e.path().extension().string();
      if (!e.is_regular_file() || (ext != ".cpp" && ext != ".hpp")) continue;
      const std::string rel = fs::relative(e.path(), root).generic_string();
      if (rel == "engine/core/error.cpp") continue;  // the codes' names, not a raise
      std::istringstream in(readAll(e.path()));
      for (std::string line; std::getline(in, line);) {
        const auto code = line.find("//");
        const std::string text = code == std::string::npos ? line : line.substr(0, code);
        const auto n =
            std::distance(std::sregex_iterator(text.begin(), text.end(), raise), std::sregex_iterator());
        if (n > 0) found[rel + " " + "ErrorCode"] += static_cast<int>(n);
      }
      if (rel == "host/cli/cli.cpp" &&
          readAll(e.path()).find("catch (const std::exception&") != std::string::npos)
        found[rel + " " + "std::exception"] += 1;
    }
  }
  // The doc's table rows: | `path` | what | count | why |
  const std::string doc = readAll(root / "docs/reliability.md");
  const auto begin = doc.find("<!-- exit-1 paths: begin -->"), end = doc.find("<!-- exit-1 paths: end -->");
  ASSERT_NE(begin, std::string::npos) << "docs/reliability.md lacks the exit-1 table";
  ASSERT_NE(end, std::string::npos);
  std::map<std::string, int> listed;
  const std::regex row(R"(\|\s*`([^`]+)`\s*\|\s*`?([A-Za-z:]+)`?\s*\|\s*(\d+)\s*\|)");
  const std::string table = doc.substr(begin, end - begin);
  for (auto it = std::sregex_iterator(table.begin(), table.end(), row); it != std::sregex_iterator(); ++it)
    listed[(*it)[1].str() + " " + (*it)[2].str()] = std::stoi((*it)[3].str());
  std::string missing, stale;
  for (const auto& [where, n] : found)
    if (!listed.count(where) || listed[where] != n)
      missing += "\n  | `" + where.substr(0, where.find(' ')) + "` | " + where.substr(where.find(' ') + 1) +
                 " | " + std::to_string(n) + " |";
  for (const auto& [where, n] : listed)
    if (!found.count(where) || found[where] != n)
      stale += "\n  " + where + " (listed " + std::to_string(n) + ")";
  EXPECT_TRUE(missing.empty())
      << "exit-1 paths in the sources that docs/reliability.md does not list (review "
         "each: is it a bug, not bad input? then list it):"
      << missing;
  EXPECT_TRUE(stale.empty()) << "rows of docs/reliability.md's exit-1 table that the sources no longer have:"
                             << stale;
  EXPECT_GT(found.size(), 10u) << "the scan found almost nothing: wrong source folder?";
}
