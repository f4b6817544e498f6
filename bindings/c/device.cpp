// Device listing and opening: strand_device_* of strand.h.
#include <string>

#include "boundary.hpp"
#include "copy_text.hpp"
#include "handles.hpp"
#include "strand/device.hpp"

namespace strand::capi {
namespace {

BackendKind backendOf(strand_backend_kind kind) {
  switch (kind) {
    case STRAND_BACKEND_CPU:
      return BackendKind::Cpu;
    case STRAND_BACKEND_VULKAN:
      return BackendKind::Vulkan;
    case STRAND_BACKEND_OPENCL:
      return BackendKind::OpenCL;
  }
  throw Error(ErrorCode::InvalidArgument, "device",
              "unknown backend kind " + std::to_string(static_cast<int>(kind)) +
                  " (STRAND_BACKEND_CPU, _VULKAN or _OPENCL)");
}

strand_backend_kind kindOf(BackendKind kind) {
  switch (kind) {
    case BackendKind::Cpu:
      return STRAND_BACKEND_CPU;
    case BackendKind::Vulkan:
      return STRAND_BACKEND_VULKAN;
    case BackendKind::OpenCL:
      return STRAND_BACKEND_OPENCL;
  }
  return STRAND_BACKEND_CPU;
}

strand_device_type typeOf(DeviceType type) {
  switch (type) {
    case DeviceType::DiscreteGpu:
      return STRAND_DEVICE_DISCRETE_GPU;
    case DeviceType::IntegratedGpu:
      return STRAND_DEVICE_INTEGRATED_GPU;
    case DeviceType::VirtualGpu:
      return STRAND_DEVICE_VIRTUAL_GPU;
    case DeviceType::Cpu:
      return STRAND_DEVICE_CPU;
    case DeviceType::Other:
      return STRAND_DEVICE_OTHER;
  }
  return STRAND_DEVICE_OTHER;
}

strand_device_info toC(const DeviceInfo& d) {
  strand_device_info out{};
  out.backend = kindOf(d.backend);
  out.index = d.index;
  copyText(out.name, d.name);
  copyText(out.driver, d.driver);
  copyText(out.api, d.api);
  out.type = typeOf(d.type);
  out.subgroup_size = d.subgroupSize;
  out.fp16 = d.fp16 ? 1 : 0;
  out.fp64 = d.fp64 ? 1 : 0;
  out.float_atomics = d.floatAtomics ? 1 : 0;
  out.global_memory_bytes = d.globalMemoryBytes;
  out.compute_units = d.computeUnits;
  return out;
}

}  // namespace
}  // namespace strand::capi

using namespace strand::capi;

extern "C" {

const char* strand_backend_name(strand_backend_kind kind) {
  switch (kind) {
    case STRAND_BACKEND_CPU:
    case STRAND_BACKEND_VULKAN:
    case STRAND_BACKEND_OPENCL:
      return strand::toString(backendOf(kind));
  }
  return "unknown";
}

strand_status strand_device_count(strand_backend_kind kind, size_t* count) {
  return guarded([&] {
    requireOutput(count, "count");
    *count = strand::enumerateDevices(backendOf(kind)).size();
  });
}

strand_status strand_device_info_get(strand_backend_kind kind, size_t index, strand_device_info* info) {
  return guarded([&] {
    requireOutput(info, "info");
    std::string why;
    const auto devs = strand::enumerateDevices(backendOf(kind), &why);
    if (index >= devs.size()) {
      throw strand::Error(strand::ErrorCode::BackendUnavailable, strand_backend_name(kind),
                          "no device #" + std::to_string(index) + " (" + std::to_string(devs.size()) +
                              " found" + (why.empty() ? "" : ": " + why) + ")");
    }
    *info = toC(devs[index]);
  });
}

strand_status strand_device_create(strand_backend_kind kind, size_t index, strand_device** device) {
  return guarded([&] {
    requireOutput(device, "device");
    strand::DeviceRequest request;
    request.backend = strand::toString(backendOf(kind));
    request.device = "#" + std::to_string(index);
    auto handle = std::make_unique<strand_device>();
    handle->backend = strand::createBackend(request);
    *device = devices().adopt(std::move(handle));
  });
}

strand_status strand_device_get_info(const strand_device* device, strand_device_info* info) {
  return guarded([&] {
    const strand_device& d = devices().get(device);
    requireOutput(info, "info");
    *info = toC(d.backend->info());
  });
}

strand_status strand_device_destroy(strand_device* device) {
  if (!device) return guarded([] {});
  return guarded([&] { devices().release(device); });
}

}  // extern "C"
