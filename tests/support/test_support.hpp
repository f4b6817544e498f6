// Shared helpers for the GoogleTest suite: which backends to run, and
// comparisons between images.
#pragma once

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "strand/backend.hpp"
#include "strand/error.hpp"
#include "strand/image.hpp"

namespace strand::test {

// The CPU backend plus every GPU backend whose driver is present here
// (lavapipe, PoCL in CI). Prints why a backend is absent.
std::vector<BackendKind> availableBackends();
// Creates the first device of kind, or returns nullptr and sets *why.
std::unique_ptr<Backend> makeBackend(BackendKind kind, std::string* why);

// A shell command's exit code and output, captured through files in dir.
struct CliRun {
  int code = -1;
  std::string out, err;
};
CliRun runCommand(const std::string& command, const std::filesystem::path& dir);

// The non-empty lines of a command's output (JSON Lines records, say).
std::vector<std::string> nonEmptyLines(const std::string& text);

// A 128x96 8-bit grey PNG of uniform noise (cv::randu's fixed seed), the
// input of the command-line tests that need any readable image.
void writeNoisePng(const std::filesystem::path& path);
// Regular files in dir whose name ends in suffix ("" counts them all); 0
// when dir is not a folder.
std::size_t filesIn(const std::filesystem::path& dir, const std::string& suffix = "");

// The message of the strand::Error that f throws; a test failure when f
// throws nothing or an error of another code.
template <typename F>
std::string errorOf(F&& f, ErrorCode expected) {
  try {
    f();
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), expected) << e.what();
    return e.what();
  }
  ADD_FAILURE() << "no error thrown";
  return {};
}

float maxAbs(const Image& a);
float maxAbsDiff(const Image& a, const Image& b);

}  // namespace strand::test
