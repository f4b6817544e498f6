// --help of every command, generated from the option definitions, and the
// parse errors (unknown option, missing value, bad number) as exit code 2
// with one line on stderr.
#include <gtest/gtest.h>

#include <unistd.h>
#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "strand/stage_registry.hpp"
#include "support/test_support.hpp"

using namespace strand;
namespace fs = std::filesystem;

namespace {

using test::CliRun;
using Names = std::vector<std::string>;

Names join(std::initializer_list<Names> lists) {
  Names out;
  for (const Names& l : lists) out.insert(out.end(), l.begin(), l.end());
  return out;
}

const Names kBackend{"--backend", "--device", "--fallback"};
const Names kFrangi{"--sigma", "--sigmas", "--beta", "--c", "--bright", "--dark"};
const Names kBlur{"--blur", "--blur-mode"};
const Names kFlow{"--alpha", "--gamma",  "--scale", "--levels",    "--min-size", "--outer",
                  "--inner", "--solver", "--omega", "--presmooth", "--border"};

// Every command's options and positionals: the names scripts rely on.
const std::map<std::string, Names>& expectedOptions() {
  static const std::map<std::string, Names> m{
      {"info", {"--json"}},
      {"frangi",
       join({{"INPUT", "OUTPUT.tif", "--channel", "--direction", "--scale-out"}, kBackend, kFrangi, kBlur})},
      {"bench", join({{"STAGE", "--size", "--input", "--channel", "--stage", "--frames", "--warmup",
                       "--in-flight", "--wall", "--json"},
                      kBackend,
                      kFrangi,
                      kBlur,
                      kFlow})},
      {"demo",
       {"--input", "--out", "--size", "--frames", "--warmup", "--flow-pairs", "--no-blur", "--json",
        "--tolerance-scale", "--channel"}},
      {"eval-blur", {"--json"}},
      {"calibrate-stereo",
       {"--left", "--right", "--board", "--square", "--pattern", "--out", "--min-views", "--max-view-error",
        "--alpha", "--fix-k3", "--zero-tangent", "--json"}},
      {"calibrate-mirror",
       {"--image", "--camera", "--grid", "--spacing", "--pattern", "--nominal-distance", "--nominal-theta",
        "--nominal-phi", "--out", "--direct-region", "--mirror-region", "--mirror-side", "--solver",
        "--step-scale", "--max-iterations", "--fixed-pose", "--json"}},
      {"flow", join({{"FRAME1", "FRAME2", "OUT.flo", "--visualize", "--channel"}, kBackend, kFlow})},
      {"eval-flow", join({{"--dataset", "--json"}, kBackend, kFlow})},
      {"eval-frangi", join({{"--json"}, kBackend})},
      {"motion-segment",
       join({{"FRAME1", "FRAME2", "OUT_MASK.png", "--direction", "--lambda", "--k", "--temporal-alpha",
              "--previous", "--channel", "--flow-out", "--residual-out", "--json"},
             kBackend,
             kFlow})},
      {"rectify", join({{"INPUT", "--rig", "--left", "--right", "--stereo-layout", "--lines", "--start",
                         "--frames", "--step", "--fps", "--json", "--quiet"},
                        kBackend})},
      {"triangulate", {"--rig", "--points", "--out", "--json"}},
      {"synth-thread",
       {"CASE", "--out", "--frames", "--size", "--fps", "--seed", "--video", "--diameter", "--blur",
        "--noise", "--json", "--quiet"}},
      {"synth-needle", {"--out", "--frames", "--size", "--fps", "--seed", "--video", "--json", "--quiet"}},
      {"eval-needle", {"--track", "--truth", "--pixel-pitch", "--json"}},
      {"calibrate-needle",
       {"--frames", "--kinematics", "--out", "--calibration", "--fps", "--timestamps", "--detector",
        "--entry-row", "--min-detections", "--json", "--quiet"}},
      {"track-needle",
       join({{"--frames", "--kinematics", "--calibration", "--out", "--fps", "--timestamps", "--pixel-pitch",
              "--detectors", "--no-online-correction", "--rate", "--overlay", "--published", "--entry-row",
              "--detection-delay", "--arrival-jitter", "--seed", "--json", "--quiet"},
             kBackend})},
      {"track-thread",
       join({{"--rig", "--left", "--right", "--out", "--seed", "--channel", "--max-iterations",
              "--no-velocity", "--full-frame", "--overlay", "--json", "--quiet"},
             kBackend,
             kFrangi,
             kBlur})},
      {"eval-thread", {"--track", "--truth", "--json"}},
      {"validate", join({{"--input", "--size", "--channel", "--tolerance-scale", "--json"},
                         kBackend,
                         kFrangi,
                         kBlur,
                         kFlow})},
  };
  return m;
}

// The help line of an option or positional: "  NAME ..." at the start of a line.
std::string helpLine(const std::string& help, const std::string& name) {
  std::istringstream in(help);
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("  " + name, 0) == 0 &&
        (line.size() == name.size() + 2 || line[name.size() + 2] == ' ' || line[name.size() + 2] == '='))
      return line;
  }
  return "";
}

const ParamDoc& param(const std::string& stage, const std::string& name) {
  const auto& params = findStage(stage).params;
  const auto it =
      std::find_if(params.begin(), params.end(), [&](const ParamDoc& p) { return p.name == name; });
  if (it == params.end()) throw std::runtime_error(stage + " has no parameter " + name);
  return *it;
}

// The command names of the "Commands:" section of `strand --help`.
std::set<std::string> listedCommands(const std::string& help) {
  std::set<std::string> out;
  std::istringstream in(help);
  bool inList = false;
  for (std::string line; std::getline(in, line);) {
    if (line == "Commands:") {
      inList = true;
    } else if (inList && line.empty()) {
      break;
    } else if (inList && line.rfind("  ", 0) == 0 && line[2] != ' ') {
      out.insert(line.substr(2, line.find(' ', 2) - 2));
    }
  }
  return out;
}

class CliHelp : public ::testing::Test {
 protected:
  void SetUp() override {
    const char* bin = std::getenv("STRAND_BINARY");
    ASSERT_NE(bin, nullptr) << "STRAND_BINARY is set by ctest";
    binary_ = bin;
    dir_ = fs::temp_directory_path() / ("strand_cli_help_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  CliRun run(const std::string& args) const { return test::runCommand(binary_ + " " + args, dir_); }
  void expectBadInput(const std::string& args, const std::string& mention) const {
    const CliRun r = run(args);
    EXPECT_EQ(r.code, 2) << args << "\n" << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << args << ": one-line error: " << r.err;
    EXPECT_EQ(r.err.rfind("strand: error: ", 0), 0u) << args << ": " << r.err;
    EXPECT_NE(r.err.find(mention), std::string::npos)
        << args << ": error should mention '" << mention << "': " << r.err;
    EXPECT_TRUE(r.out.empty()) << args << ": " << r.out;
  }
  std::string binary_;
  fs::path dir_;
};

}  // namespace

TEST_F(CliHelp, TopLevelHelpListsEveryCommand) {
  for (const char* flag : {"--help", "-h", "help"}) {
    const CliRun r = run(flag);
    ASSERT_EQ(r.code, 0) << flag << ": " << r.err;
    EXPECT_TRUE(r.err.empty()) << r.err;
    EXPECT_NE(r.out.find("exit codes: 0 ok, 2 bad input (one-line error), 1 internal failure"),
              std::string::npos)
        << r.out;
    std::set<std::string> expected;
    for (const auto& [name, options] : expectedOptions()) expected.insert(name);
    EXPECT_EQ(listedCommands(r.out), expected) << r.out;
  }
  // The bench STAGE list comes from the stage registry.
  EXPECT_NE(run("--help").out.find(benchNames()), std::string::npos);
}

TEST_F(CliHelp, NoArgumentsIsUsageOnStderrAndExitTwo) {
  const CliRun r = run("");
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(r.out.empty()) << r.out;
  EXPECT_NE(r.err.find("Commands:"), std::string::npos) << r.err;
}

TEST_F(CliHelp, EveryCommandHasHelpWithEachOption) {
  for (const auto& [command, options] : expectedOptions()) {
    for (const char* flag : {"--help", "-h"}) {
      const CliRun r = run(command + " " + flag);
      ASSERT_EQ(r.code, 0) << command << " " << flag << ": " << r.err;
      EXPECT_TRUE(r.err.empty()) << command << ": " << r.err;
      EXPECT_NE(r.out.find("Usage: strand " + command), std::string::npos) << r.out;
      for (const std::string& option : options) {
        EXPECT_NE(helpLine(r.out, option), "") << command << " --help should list " << option << ":\n"
                                               << r.out;
      }
    }
  }
}

TEST_F(CliHelp, StageParametersAreDocumentedByTheRegistry) {
  const std::string frangi = run("frangi --help").out;
  const ParamDoc& beta = param("frangi", "beta");
  const std::string betaLine = helpLine(frangi, "--beta");
  EXPECT_NE(betaLine.find("B=" + beta.defaultValue + " "), std::string::npos) << betaLine;
  EXPECT_NE(betaLine.find(beta.help), std::string::npos) << betaLine;
  for (const char* name : {"sigmas", "c"}) {
    const ParamDoc& p = param("frangi", name);
    const std::string line = helpLine(frangi, "--" + p.name);
    // strand frangi's c defaults to auto (docs/segmentation.md); strand bench keeps the stage's.
    const std::string shown = p.name == "c" ? "auto" : p.defaultValue;
    EXPECT_NE(line.find("=" + shown + " "), std::string::npos) << line;
    EXPECT_NE(line.find(p.help), std::string::npos) << line;
  }
  const ParamDoc& c = param("frangi", "c");
  const std::string benchC = helpLine(run("bench --help").out, "--c");
  EXPECT_NE(benchC.find("=" + c.defaultValue + " "), std::string::npos) << benchC;
  const ParamDoc& mode = param("directional_blur", "mode");
  const std::string modeLine = helpLine(frangi, "--blur-mode");
  EXPECT_NE(modeLine.find("=" + mode.defaultValue + " "), std::string::npos) << modeLine;
  EXPECT_NE(modeLine.find(mode.help), std::string::npos) << modeLine;
  // Every flow parameter with an option of its name, in every command that takes the flow options.
  for (const char* command : {"flow", "eval-flow", "motion-segment", "bench"}) {
    const std::string help = run(std::string(command) + " --help").out;
    int documented = 0;
    for (const ParamDoc& p : findStage("optical_flow").params) {
      const std::string line = helpLine(help, "--" + p.name);
      if (line.empty()) continue;
      ++documented;
      EXPECT_NE(line.find("=" + p.defaultValue + " "), std::string::npos) << command << ": " << line;
      EXPECT_NE(line.find(p.help), std::string::npos) << command << ": " << line;
    }
    EXPECT_EQ(documented, 11) << command;
  }
}

TEST_F(CliHelp, ParseErrorsAreExitTwoWithOneLine) {
  for (const auto& [command, options] : expectedOptions()) {
    expectBadInput(command + " --frobnicate", "--frobnicate: unknown option");
  }
  const std::string frangi = "frangi in.png out.tif ";
  expectBadInput(frangi + "--beta", "--beta: option needs a value");
  expectBadInput("flow a.png b.png o.flo --levels", "--levels: option needs a value");
  for (const char* garbage : {"1.5x", "abc", "nan", "inf", "-inf", "''", "1,5"}) {
    expectBadInput(frangi + "--beta " + garbage, "--beta: expected a number");
  }
  for (const char* garbage : {"3.5", "1e3", "0x10", "7k", "''", "99999999999"}) {
    expectBadInput("flow a.png b.png o.flo --levels " + std::string(garbage),
                   "--levels: expected an integer");
  }
  expectBadInput(frangi + "--sigmas 1,x", "--sigmas: expected a number");
  expectBadInput(frangi + "--c 3q", "--c: expected a number");
  expectBadInput("bench frangi --size 64xq", "--size");
  expectBadInput(frangi + "--sigma 2 --sigmas 1,2", "either --sigma or --sigmas");
  expectBadInput("frangi in.png out.tif extra.tif", "unexpected argument 'extra.tif'");
  expectBadInput("info extra", "unexpected argument 'extra'");
  expectBadInput("calibrate-stereo --left 'l/*.png' --right 'r/*.png' --board 9x6 --square 25", "--out");
  expectBadInput("eval-flow --json", "--dataset DIR is required");
  expectBadInput("--frobnicate", "unknown command");
}

TEST_F(CliHelp, RepeatedOptionTakesTheLastValue) {
  // As before CLI11: no error, the last value wins (here the bad one).
  expectBadInput("frangi in.png out.tif --beta 0.5 --beta -1", "beta");
}

TEST_F(CliHelp, BenchProgramsHaveHelp) {
  const fs::path dir = fs::path(binary_).parent_path();
  for (const char* program : {"strand_bench", "strand_stereo_bench", "strand_flow_bench"}) {
    const fs::path bin = dir / program;
    if (!fs::exists(bin)) {
      std::printf("%s not built (STRAND_BUILD_BENCH=OFF?)\n", program);
      continue;
    }
    const CliRun help = test::runCommand(bin.string() + " --help", dir_);
    EXPECT_EQ(help.code, 0) << program << ": " << help.err;
    EXPECT_NE(help.out.find("--sizes"), std::string::npos) << help.out;
    const CliRun bad = test::runCommand(bin.string() + " --frobnicate", dir_);
    EXPECT_EQ(bad.code, 2) << program;
    EXPECT_EQ(bad.err.rfind(std::string(program) + ": error: --frobnicate: unknown option", 0), 0u)
        << bad.err;
    EXPECT_NE(bad.err.find("--sizes"), std::string::npos) << "the options follow the error: " << bad.err;
  }
}
