#include "opencl/opencl_device.hpp"

#include <algorithm>
#include <cstdio>
#include <limits>
#include <sstream>

#include "opencl/opencl_check.hpp"
#include "opencl/opencl_handle.hpp"
#include "strand/error.hpp"

namespace strand::opencl {

namespace {

std::string trimNul(std::string s) {
  while (!s.empty() && (s.back() == '\0' || s.back() == ' ')) s.pop_back();
  return s;
}

bool hasExtension(const std::string& extensions, const std::string& name) {
  std::istringstream in(extensions);
  std::string word;
  while (in >> word) {
    if (word == name) return true;
  }
  return false;
}

std::uint32_t clampU32(std::uint64_t v) {
  return static_cast<std::uint32_t>(std::min<std::uint64_t>(v, std::numeric_limits<std::uint32_t>::max()));
}

}  // namespace

std::string deviceString(cl_device_id device, cl_device_info what, const char* name) {
  std::size_t size = 0;
  check(clGetDeviceInfo(device, what, 0, nullptr, &size), "clGetDeviceInfo", name);
  std::string s(size, '\0');
  if (size > 0) check(clGetDeviceInfo(device, what, size, s.data(), nullptr), "clGetDeviceInfo", name);
  return trimNul(std::move(s));
}

std::string platformString(cl_platform_id platform, cl_platform_info what, const char* name) {
  std::size_t size = 0;
  check(clGetPlatformInfo(platform, what, 0, nullptr, &size), "clGetPlatformInfo", name);
  std::string s(size, '\0');
  if (size > 0) check(clGetPlatformInfo(platform, what, size, s.data(), nullptr), "clGetPlatformInfo", name);
  return trimNul(std::move(s));
}

ClVersion parseVersion(const std::string& text) {
  ClVersion v;
  int major = 0;
  int minor = 0;
  if (std::sscanf(text.c_str(), "OpenCL %d.%d", &major, &minor) == 2) {
    v.major = major;
    v.minor = minor;
  }
  return v;
}

std::string unusableReason(cl_device_id device) {
  const std::string version = deviceString(device, CL_DEVICE_VERSION, "CL_DEVICE_VERSION");
  if (!parseVersion(version).atLeast(1, 2)) return "is " + version + ", below OpenCL 1.2";
  if (!deviceValue<cl_bool>(device, CL_DEVICE_AVAILABLE, "CL_DEVICE_AVAILABLE")) return "is not available";
  if (!deviceValue<cl_bool>(device, CL_DEVICE_COMPILER_AVAILABLE, "CL_DEVICE_COMPILER_AVAILABLE")) {
    return "has no OpenCL C compiler";
  }
  return {};
}

DeviceInfo describeDevice(cl_platform_id platform, cl_device_id device, int index) {
  DeviceInfo info;
  info.backend = BackendKind::OpenCL;
  info.index = index;
  info.name = deviceString(device, CL_DEVICE_NAME, "CL_DEVICE_NAME");
  info.driver = platformString(platform, CL_PLATFORM_NAME, "CL_PLATFORM_NAME") + " " +
                deviceString(device, CL_DRIVER_VERSION, "CL_DRIVER_VERSION");
  info.api = deviceString(device, CL_DEVICE_VERSION, "CL_DEVICE_VERSION");

  const auto type = deviceValue<cl_device_type>(device, CL_DEVICE_TYPE, "CL_DEVICE_TYPE");
  if (type & CL_DEVICE_TYPE_GPU) {
    const bool unified =
        deviceValue<cl_bool>(device, CL_DEVICE_HOST_UNIFIED_MEMORY, "CL_DEVICE_HOST_UNIFIED_MEMORY");
    info.type = unified ? DeviceType::IntegratedGpu : DeviceType::DiscreteGpu;
  } else if (type & CL_DEVICE_TYPE_CPU) {
    info.type = DeviceType::Cpu;
  } else {
    info.type = DeviceType::Other;
  }

  // Needs a built kernel; Backend creation fills it in (probeSubgroupSize).
  info.subgroupSize = 0;

  const std::string extensions = deviceString(device, CL_DEVICE_EXTENSIONS, "CL_DEVICE_EXTENSIONS");
  info.fp16 = hasExtension(extensions, "cl_khr_fp16");
  cl_device_fp_config doubleConfig = 0;
  // CL_DEVICE_DOUBLE_FP_CONFIG may be rejected by devices without fp64.
  if (clGetDeviceInfo(device, CL_DEVICE_DOUBLE_FP_CONFIG, sizeof(doubleConfig), &doubleConfig, nullptr) !=
      CL_SUCCESS) {
    doubleConfig = 0;
  }
  info.fp64 = hasExtension(extensions, "cl_khr_fp64") || doubleConfig != 0;
  info.floatAtomics = hasExtension(extensions, "cl_ext_float_atomics");

  info.globalMemoryBytes =
      deviceValue<cl_ulong>(device, CL_DEVICE_GLOBAL_MEM_SIZE, "CL_DEVICE_GLOBAL_MEM_SIZE");
  info.maxWorkgroupInvocations = clampU32(
      deviceValue<std::size_t>(device, CL_DEVICE_MAX_WORK_GROUP_SIZE, "CL_DEVICE_MAX_WORK_GROUP_SIZE"));
  info.sharedMemoryBytes =
      clampU32(deviceValue<cl_ulong>(device, CL_DEVICE_LOCAL_MEM_SIZE, "CL_DEVICE_LOCAL_MEM_SIZE"));
  info.computeUnits =
      deviceValue<cl_uint>(device, CL_DEVICE_MAX_COMPUTE_UNITS, "CL_DEVICE_MAX_COMPUTE_UNITS");
  return info;
}

std::vector<DeviceRecord> listDevices(std::string* why) noexcept {
  std::vector<DeviceRecord> out;
  std::string reasons;
  auto note = [&reasons](const std::string& s) {
    if (!reasons.empty()) reasons += "; ";
    reasons += s;
  };
  try {
    cl_uint count = 0;
    const cl_int err = clGetPlatformIDs(0, nullptr, &count);
    if (err == -1001 /* CL_PLATFORM_NOT_FOUND_KHR */) {
      note("no OpenCL ICD/platform installed (clGetPlatformIDs: " + describeError(err) + ")");
    } else if (err != CL_SUCCESS) {
      note("clGetPlatformIDs failed: " + describeError(err));
    } else if (count == 0) {
      note("no OpenCL platform found (clGetPlatformIDs returned 0 platforms)");
    } else {
      std::vector<cl_platform_id> platforms(count);
      check(clGetPlatformIDs(count, platforms.data(), nullptr), "clGetPlatformIDs");
      for (cl_platform_id platform : platforms) {
        std::string platformName = "platform";
        try {
          platformName = platformString(platform, CL_PLATFORM_NAME, "CL_PLATFORM_NAME");
          cl_uint ndev = 0;
          const cl_int derr = clGetDeviceIDs(platform, CL_DEVICE_TYPE_ALL, 0, nullptr, &ndev);
          if (derr == CL_DEVICE_NOT_FOUND || (derr == CL_SUCCESS && ndev == 0)) {
            note(platformName + ": no devices");
            continue;
          }
          check(derr, "clGetDeviceIDs", platformName);
          std::vector<cl_device_id> devices(ndev);
          check(clGetDeviceIDs(platform, CL_DEVICE_TYPE_ALL, ndev, devices.data(), nullptr), "clGetDeviceIDs",
                platformName);
          for (cl_device_id device : devices) {
            try {
              const std::string reason = unusableReason(device);
              if (!reason.empty()) {
                note(platformName + " / " + deviceString(device, CL_DEVICE_NAME, "CL_DEVICE_NAME") + " " +
                     reason);
                continue;
              }
              DeviceRecord rec;
              rec.platform = platform;
              rec.device = device;
              rec.info = describeDevice(platform, device, static_cast<int>(out.size()));
              out.push_back(std::move(rec));
            } catch (const std::exception& e) {
              note(platformName + ": a device could not be queried: " + e.what());
            }
          }
        } catch (const std::exception& e) {
          note(platformName + ": " + e.what());
        }
      }
    }
  } catch (const std::exception& e) {
    note(std::string("enumeration failed: ") + e.what());
  } catch (...) {
    note("enumeration failed");
  }
  if (out.empty() && why != nullptr) {
    try {
      *why = reasons.empty() ? "no OpenCL 1.2 device found" : reasons;
    } catch (...) {
    }
  }
  return out;
}

std::uint32_t probeSubgroupSize(cl_context context, cl_device_id device) noexcept {
  static const char* kSource = "__kernel void strand_probe(__global int* p) { p[get_global_id(0)] = 0; }\n";
  cl_int err = CL_SUCCESS;
  const Program program = Program::adopt(clCreateProgramWithSource(context, 1, &kSource, nullptr, &err));
  if (err != CL_SUCCESS || !program) return 0;
  if (clBuildProgram(program.get(), 1, &device, "-cl-std=CL1.2", nullptr, nullptr) != CL_SUCCESS) return 0;
  const Kernel kernel = Kernel::adopt(clCreateKernel(program.get(), "strand_probe", &err));
  if (err != CL_SUCCESS || !kernel) return 0;
  std::size_t multiple = 0;
  if (clGetKernelWorkGroupInfo(kernel.get(), device, CL_KERNEL_PREFERRED_WORK_GROUP_SIZE_MULTIPLE,
                               sizeof(multiple), &multiple, nullptr) != CL_SUCCESS) {
    return 0;
  }
  return clampU32(multiple);
}

}  // namespace strand::opencl
