// OpenCL backend factory. Any OpenCL >= 1.2 device, PoCL included.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "strand/backend.hpp"

namespace strand::opencl {

// Devices of all platforms, in platform order; empty when no ICD is found.
std::vector<DeviceInfo> enumerate(std::string* why);
// index is DeviceInfo::index from enumerate(). Throws BackendUnavailable.
std::unique_ptr<Backend> create(int index);

}  // namespace strand::opencl
