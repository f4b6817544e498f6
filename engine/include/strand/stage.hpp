// Stages are operators with named ports (the Holoscan setup/compute split):
// setup() declares what a stage reads and writes, compute() records its work
// for one frame into the frame's command list. Data stays on the device
// between stages.
#pragma once

#include <any>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "strand/backend.hpp"

namespace strand {

// A float32 image in device memory, channels interleaved like strand::Image.
struct DeviceImage {
  Buffer buffer;
  int width = 0;
  int height = 0;
  int channels = 0;
};

struct PortSpec {
  std::string name;
  int channels = 1;
};

struct StageSpec {
  std::vector<PortSpec> inputs;
  std::vector<PortSpec> outputs;
};

// What a stage sees while it records one frame.
class StageContext {
 public:
  StageContext(Backend& backend, CommandList& commands, int width, int height,
               std::map<std::string, DeviceImage>& ports, std::map<std::string, Buffer>& scratch,
               std::string stageName);
  Backend& backend() { return backend_; }
  CommandList& commands() { return commands_; }
  int width() const { return width_; }
  int height() const { return height_; }
  const DeviceImage& input(const std::string& port) const;
  const DeviceImage& output(const std::string& port) const;
  // A buffer private to this stage and frame slot, kept across frames.
  Buffer scratch(const std::string& key, std::size_t bytes);

 private:
  Backend& backend_;
  CommandList& commands_;
  int width_;
  int height_;
  std::map<std::string, DeviceImage>& ports_;
  std::map<std::string, Buffer>& scratch_;
  std::string stageName_;
};

class Stage {
 public:
  virtual ~Stage() = default;
  virtual std::string name() const = 0;
  virtual StageSpec setup() const = 0;
  // Checks parameters against the frame size; throws InvalidArgument.
  virtual void validate(int width, int height) const = 0;
  virtual void compute(StageContext& ctx) = 0;
  // The Params the stage was made with (FrangiParams, ...), so that a
  // benchmark record can say what produced it; empty for a stage without.
  virtual std::any parameters() const { return {}; }
};

}  // namespace strand
