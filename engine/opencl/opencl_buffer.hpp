// Device buffers: one cl_mem per strand::Buffer. Allocations are rounded up
// to whole 32-bit words (at least one), so fill() can set every word with
// clEnqueueFillBuffer; Buffer::bytes() stays what was asked for.
#pragma once

#include <CL/cl.h>

#include <cstddef>

#include "opencl/opencl_handle.hpp"
#include "strand/backend.hpp"

namespace strand::opencl {

struct ClBuffer final : Buffer::Impl {
  Mem mem;
  cl_context context = nullptr;  // the cl_mem keeps its context alive
  std::size_t allocatedBytes = 0;
};

// Throws DeviceFailure when clCreateBuffer fails.
Buffer createBuffer(cl_context context, std::size_t bytes);

// The ClBuffer behind `buffer`; throws InvalidArgument when it is empty, not an
// OpenCL buffer, or from another cl_context. `what` names it in the message.
const ClBuffer& requireBuffer(const Buffer& buffer, cl_context context, const std::string& what);

}  // namespace strand::opencl
