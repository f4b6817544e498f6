// Device enumeration and choice across the three backends.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "strand/backend.hpp"

namespace strand {

// Devices of one backend; empty (never an exception) when its driver or
// loader is absent. `why` receives the reason when the list is empty.
std::vector<DeviceInfo> enumerateDevices(BackendKind kind, std::string* why = nullptr);
std::vector<DeviceInfo> enumerateAllDevices();

struct DeviceRequest {
  std::string backend = "auto";  // cpu | vulkan | opencl | auto
  std::string device;            // substring of the device name, or "#N" for an index; empty = first
  bool allowFallback = false;    // on failure, fall back to the cpu backend
};

// auto prefers a discrete GPU, then an integrated GPU, then cpu. An
// unavailable backend or device throws BackendUnavailable listing what was
// found, unless allowFallback is set.
std::unique_ptr<Backend> createBackend(const DeviceRequest& request);

// One human-readable line per device found, for error messages and `strand info`.
std::string describeDevices(const std::vector<DeviceInfo>& devices);

}  // namespace strand
