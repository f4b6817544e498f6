// Running Strand on OpenCL objects the caller already has (VkFFT style: the
// caller owns the native handles). wrap() takes its own reference to each
// handle (clRetain*) and releases only those, so the caller may release its
// references whenever it likes, before or after the Backend goes away.
#pragma once

#include <CL/cl.h>

#include <memory>
#include <string>
#include <vector>

#include "strand/backend.hpp"

namespace strand::opencl {

// The factory of engine/opencl/opencl_backend.hpp, declared here too for code
// outside the engine (applications, tests): devices of all platforms in
// platform order, empty (never an exception) without an ICD, *why saying why;
// create() throws BackendUnavailable for an index not in that list.
std::vector<DeviceInfo> enumerate(std::string* why);
std::unique_ptr<Backend> create(int index);

struct NativeHandles {
  cl_context context = nullptr;
  cl_device_id device = nullptr;     // must be a device of `context`
  cl_command_queue queue = nullptr;  // of context and device, in-order, with CL_QUEUE_PROFILING_ENABLE
};

// Throws InvalidArgument when a handle is null, the queue lacks
// CL_QUEUE_PROFILING_ENABLE (timer scopes read profiling events) or is
// out-of-order (barrier() relies on in-order execution), the queue belongs to
// another context or device, or the device is below OpenCL 1.2 or has no
// compiler. DeviceInfo::index is the device's index in enumerate(), or -1 when
// it is not listed there. Buffers of the returned Backend are cl_mem objects
// of `context`; the Backend enqueues only on `queue`.
std::unique_ptr<Backend> wrap(const NativeHandles& handles);

// Device buffers without a copy. wrapBuffer() hands the caller's cl_mem
// buffer (of `backend`'s cl_context) to the engine as a strand::Buffer of its
// CL_MEM_SIZE bytes; the Buffer holds its own reference (clRetainMemObject,
// released when the last copy goes), so the caller may release its own at
// any time. nativeMem() gives the cl_mem behind any OpenCL Buffer, without a
// new reference: it is valid while a copy of the Buffer is held. Both throw
// InvalidArgument for a backend or buffer of another API, a null or image
// cl_mem, or one of another cl_context.
Buffer wrapBuffer(Backend& backend, cl_mem mem);
cl_mem nativeMem(const Buffer& buffer);

}  // namespace strand::opencl
