// Device buffers: one cl_mem per strand::Buffer. Allocations are rounded up
// to whole 32-bit words (at least one), so fill() can set every word with
// clEnqueueFillBuffer; Buffer::bytes() stays what was asked for.
#pragma once

#include <CL/cl.h>

#include <cstddef>

#include "core/device_memory_budget.hpp"
#include "opencl/opencl_handle.hpp"
#include "strand/backend.hpp"

namespace strand::opencl {

struct ClBuffer final : Buffer::Impl {
  DeviceMemoryReservation reservation;  // declared first: released after the cl_mem
  Mem mem;
  cl_context context = nullptr;  // the cl_mem keeps its context alive
  std::size_t allocatedBytes = 0;
};

// Reserves the bytes in `budget` (InvalidArgument when the device cannot
// hold them), then allocates; throws DeviceFailure when clCreateBuffer fails.
Buffer createBuffer(cl_context context, DeviceMemoryBudget& budget, std::size_t bytes);

// The ClBuffer behind `buffer`; throws InvalidArgument when it is empty, not an
// OpenCL buffer, or from another cl_context. `what` names it in the message.
const ClBuffer& requireBuffer(const Buffer& buffer, cl_context context, const std::string& what);

}  // namespace strand::opencl
