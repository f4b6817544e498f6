// One kernel object of an embedded program entry, checked against the
// device's and the kernel's work-group limits.
#pragma once

#include <CL/cl.h>

#include <array>
#include <cstdint>
#include <string>

#include "opencl/opencl_context.hpp"
#include "opencl/opencl_handle.hpp"

namespace strand::opencl {

// "<program>_<entry>".
std::string kernelName(const std::string& program, const std::string& entry);

// Checks that program/entry is embedded and local fits the device
// (InvalidArgument, naming both numbers), builds the program through the cache
// (CompileFailure), creates kernel <program>_<entry> (CompileFailure when the
// .cl lacks it) and checks local against CL_KERNEL_WORK_GROUP_SIZE.
Kernel prepareKernel(DeviceContext& device, const std::string& program, const std::string& entry,
                     std::array<std::uint32_t, 2> local);

// CL_KERNEL_NUM_ARGS. Throws DeviceFailure.
cl_uint kernelArgCount(cl_kernel kernel);

}  // namespace strand::opencl
