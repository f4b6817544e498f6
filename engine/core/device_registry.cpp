#include <sstream>

#include "cpu/cpu_backend.hpp"
#include "opencl/opencl_backend.hpp"
#include "strand/device.hpp"
#include "strand/error.hpp"
#include "vulkan/vulkan_backend.hpp"

namespace strand {

std::vector<DeviceInfo> enumerateDevices(BackendKind kind, std::string* why) {
  switch (kind) {
    case BackendKind::Cpu:
      return {cpu::deviceInfo()};
    case BackendKind::Vulkan:
      return vulkan::enumerate(why);
    case BackendKind::OpenCL:
      return opencl::enumerate(why);
  }
  return {};
}

std::vector<DeviceInfo> enumerateAllDevices() {
  std::vector<DeviceInfo> all;
  for (BackendKind k : {BackendKind::Vulkan, BackendKind::OpenCL, BackendKind::Cpu}) {
    auto devs = enumerateDevices(k);
    all.insert(all.end(), devs.begin(), devs.end());
  }
  return all;
}

std::string describeDevices(const std::vector<DeviceInfo>& devices) {
  std::ostringstream os;
  for (const auto& d : devices) {
    os << "  " << toString(d.backend) << " #" << d.index << ": " << d.name << " [" << toString(d.type)
       << "]\n";
  }
  return os.str();
}

namespace {

std::unique_ptr<Backend> createOn(const DeviceInfo& d) {
  switch (d.backend) {
    case BackendKind::Cpu:
      return cpu::create();
    case BackendKind::Vulkan:
      return vulkan::create(d.index);
    case BackendKind::OpenCL:
      return opencl::create(d.index);
  }
  throw Error(ErrorCode::Internal, "createBackend", "unknown backend kind");
}

bool matches(const DeviceInfo& d, const std::string& want) {
  if (want.empty()) return true;
  if (want[0] == '#') return want.substr(1) == std::to_string(d.index);
  return d.name.find(want) != std::string::npos;
}

int preference(DeviceType t) {
  switch (t) {
    case DeviceType::DiscreteGpu:
      return 0;
    case DeviceType::IntegratedGpu:
      return 1;
    default:
      return 2;
  }
}

std::unique_ptr<Backend> createStrict(const DeviceRequest& req) {
  if (req.backend == "auto") {
    // Best GPU of either API; software drivers (lavapipe, PoCL) count as
    // "cpu" devices and lose to the native cpu backend.
    const DeviceInfo* best = nullptr;
    std::vector<DeviceInfo> all;
    for (BackendKind k : {BackendKind::Vulkan, BackendKind::OpenCL}) {
      auto devs = enumerateDevices(k);
      all.insert(all.end(), devs.begin(), devs.end());
    }
    for (const auto& d : all) {
      if (!matches(d, req.device) || preference(d.type) > 1) continue;
      if (!best || preference(d.type) < preference(best->type)) best = &d;
    }
    if (best) return createOn(*best);
    if (req.device.empty()) return cpu::create();
    throw Error(
        ErrorCode::BackendUnavailable, "auto",
        "no GPU device matches '" + req.device + "'; found:\n" + describeDevices(enumerateAllDevices()));
  }
  const BackendKind kind = parseBackendKind(req.backend);
  std::string why;
  const auto devs = enumerateDevices(kind, &why);
  if (devs.empty()) {
    throw Error(ErrorCode::BackendUnavailable, req.backend,
                "backend not available (" + why + "); found:\n" + describeDevices(enumerateAllDevices()));
  }
  for (const auto& d : devs) {
    if (matches(d, req.device)) return createOn(d);
  }
  throw Error(ErrorCode::BackendUnavailable, req.backend,
              "no device matches '" + req.device + "'; found:\n" + describeDevices(devs));
}

}  // namespace

std::unique_ptr<Backend> createBackend(const DeviceRequest& request) {
  try {
    return createStrict(request);
  } catch (const Error& e) {
    const bool unavailable =
        e.code() == ErrorCode::BackendUnavailable || e.code() == ErrorCode::DeviceFailure;
    if (!request.allowFallback || !unavailable) throw;
    return cpu::create();
  }
}

}  // namespace strand
