#include "opencl/opencl_kernel.hpp"

#include "opencl/opencl_check.hpp"
#include "strand/error.hpp"

namespace strand::opencl {

namespace {

void requireLocalFits(const DeviceContext& device, const std::string& what,
                      std::array<std::uint32_t, 2> local) {
  const std::string context = "opencl: " + what;
  if (local[0] == 0 || local[1] == 0) {
    throw Error(
        ErrorCode::InvalidArgument, context,
        "local size " + std::to_string(local[0]) + "x" + std::to_string(local[1]) + " has a zero axis");
  }
  const std::uint64_t invocations = std::uint64_t{local[0]} * local[1];
  if (invocations > device.maxWorkGroupSize) {
    throw Error(ErrorCode::InvalidArgument, context,
                "local size " + std::to_string(local[0]) + "x" + std::to_string(local[1]) + " = " +
                    std::to_string(invocations) + " work items exceeds CL_DEVICE_MAX_WORK_GROUP_SIZE " +
                    std::to_string(device.maxWorkGroupSize) + " of " + device.info.name);
  }
  for (std::size_t axis = 0; axis < 2; ++axis) {
    if (local[axis] > device.maxWorkItemSizes[axis]) {
      throw Error(ErrorCode::InvalidArgument, context,
                  std::string("local.") + (axis == 0 ? "x " : "y ") + std::to_string(local[axis]) +
                      " exceeds CL_DEVICE_MAX_WORK_ITEM_SIZES[" + std::to_string(axis) + "] " +
                      std::to_string(device.maxWorkItemSizes[axis]) + " of " + device.info.name);
    }
  }
}

}  // namespace

std::string kernelName(const std::string& program, const std::string& entry) {
  return program + "_" + entry;
}

Kernel prepareKernel(DeviceContext& device, const std::string& program, const std::string& entry,
                     std::array<std::uint32_t, 2> local) {
  const std::string what = program + "/" + entry;
  requireKnownEntry(program, entry);
  requireLocalFits(device, what, local);
  const Program built = device.programs.get(program, local);

  const std::string name = kernelName(program, entry);
  cl_int err = CL_SUCCESS;
  Kernel kernel = Kernel::adopt(clCreateKernel(built.get(), name.c_str(), &err));
  if (err == CL_INVALID_KERNEL_NAME) {
    throw Error(ErrorCode::CompileFailure, "opencl: clCreateKernel " + what,
                describeError(err) + ": kernels/" + program + ".cl has no __kernel " + name);
  }
  check(err, "clCreateKernel", name);

  std::size_t kernelLimit = 0;
  check(clGetKernelWorkGroupInfo(kernel.get(), device.device.get(), CL_KERNEL_WORK_GROUP_SIZE,
                                 sizeof(kernelLimit), &kernelLimit, nullptr),
        "clGetKernelWorkGroupInfo", "CL_KERNEL_WORK_GROUP_SIZE of " + name);
  const std::uint64_t invocations = std::uint64_t{local[0]} * local[1];
  if (invocations > kernelLimit) {
    throw Error(ErrorCode::InvalidArgument, "opencl: " + what,
                "local size " + std::to_string(local[0]) + "x" + std::to_string(local[1]) + " = " +
                    std::to_string(invocations) + " work items exceeds CL_KERNEL_WORK_GROUP_SIZE " +
                    std::to_string(kernelLimit) + " of kernel " + name + " on " + device.info.name);
  }
  return kernel;
}

cl_uint kernelArgCount(cl_kernel kernel) {
  cl_uint count = 0;
  check(clGetKernelInfo(kernel, CL_KERNEL_NUM_ARGS, sizeof(count), &count, nullptr), "clGetKernelInfo",
        "CL_KERNEL_NUM_ARGS");
  return count;
}

}  // namespace strand::opencl
