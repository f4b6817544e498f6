// The `strand` subcommands and the option groups they share.
#pragma once

#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "strand/backend.hpp"
#include "strand/cli/app.hpp"
#include "strand/device.hpp"
#include "strand/directional_blur.hpp"
#include "strand/frangi.hpp"
#include "strand/io/frame_source.hpp"
#include "strand/io/json.hpp"
#include "strand/optical_flow.hpp"

namespace strand::cli {

// A subcommand of the `strand` app and what runs it once its options are
// parsed (returns the exit code).
struct Command {
  CLI::App* app = nullptr;
  std::function<int()> run;
};

// The exit code of a command whose checks ran and failed (strand validate,
// strand demo): not bad input (2), not an internal failure (1).
inline constexpr int kExitCheckFailed = 3;

// Each adds its subcommand, with its options, to the `strand` app.
Command addInfo(CLI::App& strand);
Command addFrangi(CLI::App& strand);
Command addBench(CLI::App& strand);
Command addDemo(CLI::App& strand);
Command addEvalBlur(CLI::App& strand);
Command addCalibrateStereo(CLI::App& strand);
Command addCalibrateMirror(CLI::App& strand);
Command addFlow(CLI::App& strand);
Command addEvalFlow(CLI::App& strand);
Command addEvalFrangi(CLI::App& strand);
Command addMotionSegment(CLI::App& strand);
Command addRectify(CLI::App& strand);
Command addTriangulate(CLI::App& strand);
Command addSynthThread(CLI::App& strand);
Command addSynthNeedle(CLI::App& strand);
Command addEvalNeedle(CLI::App& strand);
Command addValidate(CLI::App& strand);
Command addCalibrateNeedle(CLI::App& strand);
Command addTrackNeedle(CLI::App& strand);
Command addTrackThread(CLI::App& strand);
Command addEvalThread(CLI::App& strand);

// The shared option groups: each is defined once and added to every command
// that takes it. Where an option is a stage parameter, its help and default
// come from the stage registry's ParamDoc.

// --backend cpu|vulkan|opencl|auto, --device NAME|#INDEX, --fallback.
void addBackendOptions(CLI::App& app, DeviceRequest& request);
// Opens the requested backend; notes on stderr when it fell back to cpu.
std::unique_ptr<Backend> openBackend(const DeviceRequest& request);

// --sigma S | --sigmas a,b,..., --beta B, --c C|auto, --bright | --dark.
struct FrangiOptions {
  std::optional<float> sigma;
  std::optional<std::string> sigmas, c;
  float beta = FrangiParams{}.beta;
  bool bright = false, dark = false;
  // Without --c: c = auto when set (strand frangi, docs/segmentation.md
  // says why), else the stage's default c (strand bench keeps comparable timings).
  bool cAutoByDefault = false;
  // Rejects conflicting options, then FrangiParams::validate().
  FrangiParams params() const;
};
void addFrangiOptions(CLI::App& app, FrangiOptions& options);

// --blur SIGMA, --blur-mode sign|tensor.
struct BlurOptions {
  std::optional<float> sigma;
  std::optional<std::string> mode;
  // nullopt without --blur.
  std::optional<BlurParams> params() const;
};
void addBlurOptions(CLI::App& app, BlurOptions& options);

// --alpha, --gamma, --scale (eta), --levels, --min-size, --outer, --inner,
// --solver (SOR iterations), --omega, --presmooth, --border clamp|mirror.
struct FlowOptions {
  FlowParams values;
  std::optional<std::string> border;
  // values with --border applied, validated.
  FlowParams params() const;
};
void addFlowOptions(CLI::App& app, FlowOptions& options);

// What a command that takes a sequence reads and writes:
// --start, --frames, --step, --fps (io::FrameRange and the timestamp
// fallback), --overlay OUT (a video by extension or a folder of PNGs),
// --json (JSON Lines on stdout), --no-images, --quiet (no progress).
struct SequenceOptions {
  std::optional<int> start, frames, step;
  std::optional<float> fps;
  std::optional<std::string> overlay;
  bool json = false, noImages = false, quiet = false;
  // The source options, validated.
  io::SourceOptions source() const;
  // The overlay video's frame rate: --fps, else the source's rate divided
  // by --step, so the overlay plays at the speed of the source.
  double overlayFps(const io::SourceInfo& source) const;
};
void addSequenceOptions(CLI::App& app, SequenceOptions& options, const std::string& overlayHelp);

// True when INPUT names one image file (an image extension, and either the
// file exists or the name has no wildcard): the commands keep their
// single-image behaviour and messages for it.
bool isSingleImageInput(const std::string& input);

// --channel -1|0|1|2: which channel of a colour input (-1: luma).
void addChannelOption(CLI::App& app, int& channel);
// --max-pixels N: the pixel cap (io::setMaxImagePixels), for commands that
// read images.
void addMaxPixelsOption(CLI::App& app);

}  // namespace strand::cli
