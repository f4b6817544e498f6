// The registries of live handles, one per type.
#include "handles.hpp"

namespace strand::capi {

HandleRegistry<strand_device>& devices() {
  static HandleRegistry<strand_device> registry("device");
  return registry;
}

HandleRegistry<strand_stage>& stages() {
  static HandleRegistry<strand_stage> registry("stage");
  return registry;
}

HandleRegistry<strand_pipeline>& pipelines() {
  static HandleRegistry<strand_pipeline> registry("pipeline");
  return registry;
}

HandleRegistry<strand_frame_result>& frameResults() {
  static HandleRegistry<strand_frame_result> registry("frame result");
  return registry;
}

void requireStructSize(std::uint32_t got, std::size_t expected, const char* what) {
  if (got != expected) {
    throw BoundaryError(STRAND_ERROR_INVALID_ARGUMENT,
                        std::string(what) + " has struct_size " + std::to_string(got) + ", expected " +
                            std::to_string(expected) + ": initialise it with " + what + "_default()");
  }
}

}  // namespace strand::capi
