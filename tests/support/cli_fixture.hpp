// The base of the command-line tests: the strand binary, a temporary folder
// per test, running a command in it, and the one-line bad-input check.
#pragma once

#include <gtest/gtest.h>

#include <unistd.h>
#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "support/test_support.hpp"

namespace strand::test {

class CliFixture : public ::testing::Test {
 protected:
  // prefix names the temporary folder (one per process and test).
  explicit CliFixture(std::string prefix) : prefix_(std::move(prefix)) {}
  void SetUp() override {
    const char* bin = std::getenv("STRAND_BINARY");
    ASSERT_NE(bin, nullptr) << "STRAND_BINARY is set by the test main";
    binary_ = bin;
    dir_ = std::filesystem::temp_directory_path() /
           (prefix_ + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  CliRun run(const std::string& args) const { return runCommand(binary_ + " " + args, dir_); }
  // A command run in the test's folder that must not hang: `timeout` ends
  // it (exit 124) if it does.
  CliRun runBounded(const std::string& args) const {
    return runCommand("cd '" + dir_.string() + "' && timeout 60 " + binary_ + " " + args, dir_);
  }
  // a.png and b.png: two readable 128x96 grey images in the test's folder.
  void writeTwoNoisePngs() const {
    writeNoisePng(dir_ / "a.png");
    writeNoisePng(dir_ / "b.png");
  }
  // Exit code 2 and one stderr line "strand: error: ..." that mentions `mention`.
  void expectBadInput(const std::string& args, const std::string& mention) const {
    const CliRun r = run(args);
    EXPECT_EQ(r.code, 2) << args << "\n" << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << "one-line error: " << r.err;
    EXPECT_EQ(r.err.rfind("strand: error: ", 0), 0u) << r.err;
    EXPECT_NE(r.err.find(mention), std::string::npos)
        << "error should mention '" << mention << "': " << r.err;
  }

  std::string binary_;
  std::filesystem::path dir_;

 private:
  std::string prefix_;
};

}  // namespace strand::test
