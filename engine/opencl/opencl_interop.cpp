#include "strand/opencl_interop.hpp"

#include <string>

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

}  // namespace strand::opencl
