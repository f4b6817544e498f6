// strand::BenchInputs fed from the user's frames, for `strand bench STAGE
// --input INPUT` and `strand bench pipeline`: a benchmark that asks for the
// scene gets the current frame, one that asks for a moving pair (flow) gets
// the previous and the current frame. The benchmarks whose inputs are not
// camera frames (a rectification map, a disparity map, curve samples) cannot
// take --input: asking for them throws InvalidArgument naming the benchmark.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "strand/eval/stage_bench.hpp"
#include "strand/image.hpp"
#include "strand/io/convert.hpp"
#include "strand/stage_registry.hpp"

namespace strand::eval {

class FrameBenchInputs final : public BenchInputs {
 public:
  // bench names the benchmark in errors.
  explicit FrameBenchInputs(std::string bench) : bench_(std::move(bench)) {}
  // The frames the next BenchEntry::build reads; previous may be null (the
  // first frame, or a one-image input).
  void setFrames(const Image* previous, const Image& current) {
    previous_ = previous;
    current_ = &current;
  }
  // True once a build asked for a moving pair: the benchmark takes
  // consecutive frame pairs.
  bool wantsPairs() const { return wantsPairs_; }

  Image scene(int width, int height) override;
  std::map<std::string, Image> movingPair(int width, int height) override;
  Image rectificationMap(int, int) override { reject("a rectification map"); }
  Image disparity(int, int) override { reject("a disparity map"); }
  std::map<std::string, Image> curveSamples(int, int) override { reject("3-D curve samples"); }
  ProjectionParams projection() override { reject("a stereo rig's cameras"); }
  ReprojectParams reprojection() override { reject("a stereo rig's Q matrix"); }

 private:
  [[noreturn]] void reject(const std::string& what) const;
  const Image& current(int width, int height) const;

  std::string bench_;
  const Image* previous_ = nullptr;
  const Image* current_ = nullptr;
  bool wantsPairs_ = false;
};

// The user's frames as the benchmark reads them.
struct BenchFrames {
  std::string input;          // the INPUT string
  std::string kind;           // image, sequence, video, camera
  std::vector<Image> frames;  // grey float, all of one size
};

// Reads the first maxFrames frames of INPUT (io::openSource) as grey float
// images. Throws what openSource throws (a missing file, an empty glob or
// folder, ...), and Io naming the input when it holds no frame.
BenchFrames readBenchFrames(const std::string& input, int maxFrames, const io::GreyOptions& grey = {});

// At most this many distinct frames are held for `strand bench STAGE
// --input`; longer runs cycle through them.
inline constexpr int kMaxBenchFrames = 32;

// Times the registry's benchmark config.stage on the frames: timed frame i
// gets frame i (or pair i, i+1) of the input, cycling when the input has
// fewer. The size is the frames' (config.width and height are ignored).
// Throws InvalidArgument when the benchmark cannot take frames, or wants
// pairs and the input has one frame.
StageBenchResult benchStageOnFrames(Backend& backend, const StageBenchConfig& config,
                                    const BenchFrames& frames);

}  // namespace strand::eval
