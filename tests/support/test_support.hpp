// Shared helpers for the GoogleTest suite: which backends to run, and
// comparisons between images.
#pragma once

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "strand/backend.hpp"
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

float maxAbs(const Image& a);
float maxAbsDiff(const Image& a, const Image& b);

}  // namespace strand::test
