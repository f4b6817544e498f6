// strand.Device: one backend on one device, shared by every call and pipeline
// made with it (a Pipeline keeps its Device alive).
#pragma once

#include <memory>

#include "strand/backend.hpp"

namespace strand::python {

struct Device {
  std::unique_ptr<Backend> backend;
};

// The backend of `device`; when it is None (nullptr), a cpu backend created
// into `fallback` for the one call.
Backend& backendOf(Device* device, std::unique_ptr<Backend>& fallback);

}  // namespace strand::python
