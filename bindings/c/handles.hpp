// What the opaque handles of strand.h hold, and the registry of each type.
#pragma once

#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "handle_registry.hpp"
#include "strand.h"
#include "strand/backend.hpp"
#include "strand/pipeline.hpp"
#include "strand/stage.hpp"

// A backend, shared with the pipelines made on it so that the device handle
// may be destroyed before them.
struct strand_device {
  std::shared_ptr<strand::Backend> backend;
};

struct strand_stage {
  std::unique_ptr<strand::Stage> stage;
  std::string name;
};

struct strand_pipeline {
  std::shared_ptr<strand::Backend> backend;  // outlives `pipeline` (declared first)
  std::unique_ptr<strand::Pipeline> pipeline;
  std::vector<std::string> inputs;
};

struct strand_frame_result {
  strand::FrameResult result;
  // result.outputs in name order, for index access.
  std::vector<std::pair<const std::string*, const strand::Image*>> ports;
};

namespace strand::capi {

HandleRegistry<strand_device>& devices();
HandleRegistry<strand_stage>& stages();
HandleRegistry<strand_pipeline>& pipelines();
HandleRegistry<strand_frame_result>& frameResults();

// Requires that a params struct came from its *_default() initialiser.
void requireStructSize(std::uint32_t got, std::size_t expected, const char* what);

}  // namespace strand::capi
