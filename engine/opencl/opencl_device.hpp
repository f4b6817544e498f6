// Platform and device enumeration, and the DeviceInfo of one cl_device_id.
#pragma once

#include <CL/cl.h>

#include <cstdint>
#include <string>
#include <vector>

#include "opencl/opencl_check.hpp"
#include "strand/backend.hpp"

namespace strand::opencl {

struct DeviceRecord {
  cl_platform_id platform = nullptr;
  cl_device_id device = nullptr;  // a root device: no reference to release
  DeviceInfo info;
};

// Every usable device of every platform, in platform order; info.index is the
// running index. Usable: OpenCL >= 1.2, available, with a compiler (the
// backend builds OpenCL C from source). Never throws; when the list is empty,
// *why (if given) says why: no ICD / no platform, or what each device lacked.
std::vector<DeviceRecord> listDevices(std::string* why) noexcept;

// DeviceInfo of one device (subgroupSize 0: see probeSubgroupSize). Throws
// DeviceFailure when a query fails.
DeviceInfo describeDevice(cl_platform_id platform, cl_device_id device, int index);

// {major, minor} from "OpenCL 3.0 PoCL ..." (CL_DEVICE_VERSION format);
// {0, 0} when the text does not parse.
struct ClVersion {
  int major = 0;
  int minor = 0;
  bool atLeast(int maj, int min) const { return major > maj || (major == maj && minor >= min); }
};
ClVersion parseVersion(const std::string& text);

// Why a device cannot run the backend, or empty when it can.
std::string unusableReason(cl_device_id device);

// CL_KERNEL_PREFERRED_WORK_GROUP_SIZE_MULTIPLE of a one-line probe kernel
// built in `context`: OpenCL 1.2 has no subgroup query, and this is the SIMD
// width the compiler prefers (32 on NVIDIA, 64 on AMD, the vector width on
// PoCL). Returns 0 when the probe cannot be built or queried.
std::uint32_t probeSubgroupSize(cl_context context, cl_device_id device) noexcept;

// String queries; throw DeviceFailure.
std::string deviceString(cl_device_id device, cl_device_info what, const char* name);
std::string platformString(cl_platform_id platform, cl_platform_info what, const char* name);

// A fixed-size clGetDeviceInfo value; throws DeviceFailure.
template <typename T>
T deviceValue(cl_device_id device, cl_device_info what, const char* name) {
  T value{};
  check(clGetDeviceInfo(device, what, sizeof(T), &value, nullptr), "clGetDeviceInfo", name);
  return value;
}

}  // namespace strand::opencl
