// What one OpenCL Backend owns, shared with its command lists (which may
// outlive it): the device, one context, one in-order profiling queue and the
// program cache.
#pragma once

#include <CL/cl.h>

#include <array>
#include <cstddef>
#include <memory>
#include <mutex>

#include "core/device_memory_budget.hpp"
#include "opencl/opencl_handle.hpp"
#include "opencl/opencl_program_cache.hpp"
#include "strand/backend.hpp"

namespace strand::opencl {

struct DeviceContext {
  DeviceContext(DeviceInfo info_, cl_platform_id platform_, DeviceRef device_, Context context_,
                Queue queue_);

  DeviceInfo info;
  cl_platform_id platform;
  DeviceRef device;
  Context context;
  Queue queue;  // in-order, CL_QUEUE_PROFILING_ENABLE
  std::size_t maxWorkGroupSize = 0;
  std::array<std::size_t, 3> maxWorkItemSizes{};
  ProgramCache programs;
  // CL_DEVICE_MAX_MEM_ALLOC_SIZE per buffer, CL_DEVICE_GLOBAL_MEM_SIZE in all;
  // checked before clCreateBuffer (issue 13: PoCL aborted the process at 16000²).
  std::shared_ptr<DeviceMemoryBudget> memoryBudget;
  // Held while one command list enqueues its commands, so that the commands
  // of a list stay contiguous in the queue (timer scopes time only them).
  std::mutex submitMutex;
};

// Builds the context and queue for an enumerated device. Throws DeviceFailure.
std::shared_ptr<DeviceContext> createDeviceContext(cl_platform_id platform, cl_device_id device,
                                                   DeviceInfo info);

}  // namespace strand::opencl

namespace strand::opencl {

// The Backend over a device context (opencl_backend.cpp).
std::unique_ptr<Backend> makeBackend(std::shared_ptr<DeviceContext> device);
// The cl_context of an OpenCL Backend; InvalidArgument for another backend.
cl_context contextOf(Backend& backend);

}  // namespace strand::opencl
