// Vulkan backend factory. Any Vulkan >= 1.1 device with a compute queue,
// Mesa lavapipe included.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "strand/backend.hpp"

namespace strand::vulkan {

// Empty when the loader or every driver is missing; *why says which.
std::vector<DeviceInfo> enumerate(std::string* why);
// index is DeviceInfo::index from enumerate(). Throws BackendUnavailable.
std::unique_ptr<Backend> create(int index);

}  // namespace strand::vulkan
