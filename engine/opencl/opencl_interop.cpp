#include "strand/opencl_interop.hpp"

#include <string>

#include "opencl/opencl_buffer.hpp"
#include "opencl/opencl_check.hpp"
#include "opencl/opencl_context.hpp"
#include "opencl/opencl_device.hpp"
#include "strand/error.hpp"

namespace strand::opencl {

namespace {

template <typename T>
T queueValue(cl_command_queue queue, cl_command_queue_info what, const char* name) {
  T value{};
  check(clGetCommandQueueInfo(queue, what, sizeof(T), &value, nullptr), "clGetCommandQueueInfo", name);
  return value;
}

}  // namespace

std::unique_ptr<Backend> wrap(const NativeHandles& handles) {
  const char* context = "opencl: wrap";
  require(handles.context != nullptr, ErrorCode::InvalidArgument, context, "NativeHandles::context is null");
  require(handles.device != nullptr, ErrorCode::InvalidArgument, context, "NativeHandles::device is null");
  require(handles.queue != nullptr, ErrorCode::InvalidArgument, context, "NativeHandles::queue is null");

  const auto props =
      queueValue<cl_command_queue_properties>(handles.queue, CL_QUEUE_PROPERTIES, "CL_QUEUE_PROPERTIES");
  require((props & CL_QUEUE_PROFILING_ENABLE) != 0, ErrorCode::InvalidArgument, context,
          "the queue was created without CL_QUEUE_PROFILING_ENABLE; Strand times each stage with profiling "
          "events, so create it with that property");
  require(
      (props & CL_QUEUE_OUT_OF_ORDER_EXEC_MODE_ENABLE) == 0, ErrorCode::InvalidArgument, context,
      "the queue is out-of-order (CL_QUEUE_OUT_OF_ORDER_EXEC_MODE_ENABLE); Strand needs an in-order queue");
  require(queueValue<cl_context>(handles.queue, CL_QUEUE_CONTEXT, "CL_QUEUE_CONTEXT") == handles.context,
          ErrorCode::InvalidArgument, context, "the queue belongs to another cl_context");
  require(queueValue<cl_device_id>(handles.queue, CL_QUEUE_DEVICE, "CL_QUEUE_DEVICE") == handles.device,
          ErrorCode::InvalidArgument, context, "the queue belongs to another cl_device_id");
  const std::string reason = unusableReason(handles.device);
  require(reason.empty(), ErrorCode::InvalidArgument, context, "the device " + reason);

  cl_platform_id platform = nullptr;
  check(clGetDeviceInfo(handles.device, CL_DEVICE_PLATFORM, sizeof(platform), &platform, nullptr),
        "clGetDeviceInfo", "CL_DEVICE_PLATFORM");
  int index = -1;
  for (const auto& record : listDevices(nullptr)) {
    if (record.device == handles.device) index = record.info.index;
  }
  DeviceInfo info = describeDevice(platform, handles.device, index);

  Context ownContext;
  check(Context::retain(handles.context, ownContext), "clRetainContext");
  Queue ownQueue;
  check(Queue::retain(handles.queue, ownQueue), "clRetainCommandQueue");
  DeviceRef ownDevice;
  check(DeviceRef::retain(handles.device, ownDevice), "clRetainDevice");
  return makeBackend(std::make_shared<DeviceContext>(std::move(info), platform, std::move(ownDevice),
                                                     std::move(ownContext), std::move(ownQueue)));
}

Buffer wrapBuffer(Backend& backend, cl_mem mem) {
  const char* what = "opencl: wrapBuffer";
  const cl_context context = contextOf(backend);
  require(mem != nullptr, ErrorCode::InvalidArgument, what, "cl_mem is null");
  cl_mem_object_type type = 0;
  check(clGetMemObjectInfo(mem, CL_MEM_TYPE, sizeof(type), &type, nullptr), "clGetMemObjectInfo",
        "CL_MEM_TYPE");
  require(type == CL_MEM_OBJECT_BUFFER, ErrorCode::InvalidArgument, what, "cl_mem is an image, not a buffer");
  cl_context owner = nullptr;
  check(clGetMemObjectInfo(mem, CL_MEM_CONTEXT, sizeof(owner), &owner, nullptr), "clGetMemObjectInfo",
        "CL_MEM_CONTEXT");
  require(owner == context, ErrorCode::InvalidArgument, what,
          "cl_mem belongs to another cl_context than the backend's");
  std::size_t size = 0;
  check(clGetMemObjectInfo(mem, CL_MEM_SIZE, sizeof(size), &size, nullptr), "clGetMemObjectInfo",
        "CL_MEM_SIZE");
  auto impl = std::make_shared<ClBuffer>();
  check(Mem::retain(mem, impl->mem), "clRetainMemObject");
  impl->bytes = size;
  impl->context = context;
  impl->allocatedBytes = size;
  return Buffer(std::move(impl));
}

cl_mem nativeMem(const Buffer& buffer) {
  require(static_cast<bool>(buffer), ErrorCode::InvalidArgument, "opencl: nativeMem", "empty Buffer");
  const auto* cl = dynamic_cast<const ClBuffer*>(buffer.impl());
  require(cl != nullptr, ErrorCode::InvalidArgument, "opencl: nativeMem",
          "buffer was not created by an OpenCL backend");
  return cl->mem.get();
}

}  // namespace strand::opencl
