// The engine's stages, each registered once (engine/stages/stage_list.hpp)
// with its name, a factory, the description of its parameters and its
// benchmark hooks. `strand info`, `strand bench`, the usage text and the
// bench/ programs read this table instead of keeping their own lists.
#pragma once

#include <any>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "strand/image.hpp"
#include "strand/projection.hpp"
#include "strand/reproject.hpp"
#include "strand/stage.hpp"

namespace strand {

// One parameter of a stage's Params struct, as documented to users.
struct ParamDoc {
  std::string name;          // e.g. "sigmas"
  std::string defaultValue;  // e.g. "2"
  std::string help;
};

// A default value as the docs print it: "%g", comma-separated for lists.
std::string paramText(double value);
std::string paramText(const std::vector<float>& values);

// Stage parameters keyed by stage name ("frangi" -> FrangiParams, ...). A
// missing entry means the stage's defaults.
using StageParamSet = std::map<std::string, std::any>;

// Synthetic inputs a benchmark hook may ask for. The engine has no image
// generators of its own; host/eval implements this with its synthetic scenes
// so that `strand bench` and the OpenCV baselines in bench/ time the same data.
class BenchInputs {
 public:
  virtual ~BenchInputs() = default;
  virtual Image scene(int width, int height) = 0;  // grey suture scene in [0, 1]
  // The scene and the same scene moved by (1.3, -0.7) px: "previous", "image".
  virtual std::map<std::string, Image> movingPair(int width, int height) = 0;
  virtual Image rectificationMap(int width, int height) = 0;  // 2-channel, interleaved x, y
  virtual Image disparity(int width, int height) = 0;
  // One 3-D curve frame per pixel: "points", "tangents", "normals", "binormals".
  virtual std::map<std::string, Image> curveSamples(int width, int height) = 0;
  virtual ProjectionParams projection() = 0;  // the bench rig's cameras
  virtual ReprojectParams reprojection() = 0;
};

struct BenchRequest {
  int width = 0;
  int height = 0;
  const StageParamSet* params = nullptr;
  BenchInputs* inputs = nullptr;
  // The Params of `stage` from params, or `fallback` when none was given.
  template <class P>
  P paramsFor(const std::string& stage, P fallback = {}) const;
};

// What a benchmark hook builds: the pipeline's inputs and stages, the stage
// timers a sample sums, and the ports read back (wallReadback in addition
// when wall-clock time is measured).
struct BenchCase {
  std::map<std::string, Image> inputs;
  std::vector<std::unique_ptr<Stage>> stages;
  std::vector<std::string> timed;
  std::vector<std::string> readback;
  std::vector<std::string> wallReadback;
};

struct BenchEntry {
  std::string name;   // `strand bench NAME`
  std::string group;  // "segmentation", "flow", "stereo": which bench/ program runs it
  std::string summary;
  std::function<BenchCase(const BenchRequest&)> build;
  // What W x H counts: pixels, or samples (project, deproject: W x H curve
  // samples, throughput in millions of samples per second).
  std::string unit = "Mpix/s";
};

struct StageEntry {
  std::string name;  // Stage::name()
  std::string summary;
  std::vector<ParamDoc> params;
  // Makes the stage from its Params (an empty std::any: the defaults).
  // Throws InvalidArgument when the any holds another type.
  std::function<std::unique_ptr<Stage>(const std::any&)> make;
  std::vector<BenchEntry> benches;
};

// Every stage, in registration order.
const std::vector<StageEntry>& stageRegistry();
// Throws InvalidArgument naming the known stages when there is none.
const StageEntry& findStage(const std::string& name);
std::unique_ptr<Stage> makeStage(const std::string& name, const std::any& params = {});
// Every benchmark of every stage, and the one called name (throws
// InvalidArgument naming the known ones when there is none).
std::vector<const BenchEntry*> benchRegistry(const std::string& group = "");
const BenchEntry& findBench(const std::string& name);
// "frangi | blur | segment | ..." for usage texts and errors.
std::string benchNames(const std::string& separator = " | ");

[[noreturn]] void throwWrongParams(const std::string& stage);

// Casts a registry std::any to the stage's Params; an empty any gives the
// defaults. `stage` names the stage in the error.
template <class P>
P paramsFromAny(const std::any& params, const std::string& stage) {
  if (!params.has_value()) return P{};
  if (const P* p = std::any_cast<P>(&params)) return *p;
  throwWrongParams(stage);
}

template <class P>
P BenchRequest::paramsFor(const std::string& stage, P fallback) const {
  if (!params) return fallback;
  auto it = params->find(stage);
  return it == params->end() ? fallback : paramsFromAny<P>(it->second, stage);
}

}  // namespace strand
