// The `strand` subcommands and the option parsing they share.
#pragma once

#include <memory>
#include <optional>
#include <set>
#include <string>

#include "strand/backend.hpp"
#include "strand/cli/args.hpp"
#include "strand/directional_blur.hpp"
#include "strand/frangi.hpp"
#include "strand/optical_flow.hpp"

namespace strand::cli {

int cmdInfo(int argc, char** argv);
int cmdFrangi(int argc, char** argv);
int cmdBench(int argc, char** argv);
int cmdDemo(int argc, char** argv);
int cmdEvalBlur(int argc, char** argv);
int cmdCalibrateStereo(int argc, char** argv);
int cmdCalibrateMirror(int argc, char** argv);
int cmdFlow(int argc, char** argv);
int cmdEvalFlow(int argc, char** argv);
int cmdEvalFrangi(int argc, char** argv);
int cmdMotionSegment(int argc, char** argv);

// --backend cpu|vulkan|opencl|auto, --device NAME, --fallback.
extern const std::set<std::string> kBackendOptions;
std::unique_ptr<Backend> backendFromArgs(const Args& args);

// --sigma S | --sigmas a,b,..., --beta B, --c C|auto, --bright | --dark.
extern const std::set<std::string> kFrangiOptions;
extern const std::set<std::string> kFrangiFlags;
FrangiParams frangiFromArgs(const Args& args);
// --blur SIGMA, --blur-mode sign|tensor; nullopt without --blur.
std::optional<BlurParams> blurFromArgs(const Args& args);

// --alpha, --gamma, --scale (eta), --levels, --min-size, --outer, --inner,
// --solver (SOR iterations), --omega, --presmooth, --border clamp|mirror
// (strand flow, eval-flow; defined in cmd_flow.cpp).
extern const std::set<std::string> kFlowOptions;
FlowParams flowFromArgs(const Args& args);

std::set<std::string> merge(std::initializer_list<std::set<std::string>> sets);

}  // namespace strand::cli
