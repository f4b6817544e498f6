#include "opencl/opencl_context.hpp"

#include <algorithm>
#include <utility>
#include <vector>

#include "opencl/opencl_check.hpp"
#include "opencl/opencl_device.hpp"

namespace strand::opencl {

DeviceContext::DeviceContext(DeviceInfo info_, cl_platform_id platform_, DeviceRef device_, Context context_,
                             Queue queue_)
    : info(std::move(info_)),
      platform(platform_),
      device(std::move(device_)),
      context(std::move(context_)),
      queue(std::move(queue_)),
      programs(context.get(), device.get()) {
  maxWorkGroupSize =
      deviceValue<std::size_t>(device.get(), CL_DEVICE_MAX_WORK_GROUP_SIZE, "CL_DEVICE_MAX_WORK_GROUP_SIZE");
  const cl_uint dims = deviceValue<cl_uint>(device.get(), CL_DEVICE_MAX_WORK_ITEM_DIMENSIONS,
                                            "CL_DEVICE_MAX_WORK_ITEM_DIMENSIONS");
  std::vector<std::size_t> sizes(std::max<cl_uint>(dims, 3), 1);
  check(clGetDeviceInfo(device.get(), CL_DEVICE_MAX_WORK_ITEM_SIZES, sizeof(std::size_t) * dims, sizes.data(),
                        nullptr),
        "clGetDeviceInfo", "CL_DEVICE_MAX_WORK_ITEM_SIZES");
  for (std::size_t i = 0; i < 3; ++i) maxWorkItemSizes[i] = sizes[i];
  // The probe needs a context, hence here rather than in enumerate().
  info.subgroupSize = probeSubgroupSize(context.get(), device.get());
  std::vector<DeviceMemoryLimit> limits{
      {DeviceMemoryLimit::Scope::EachAllocation,
       deviceValue<cl_ulong>(device.get(), CL_DEVICE_MAX_MEM_ALLOC_SIZE, "CL_DEVICE_MAX_MEM_ALLOC_SIZE"),
       "CL_DEVICE_MAX_MEM_ALLOC_SIZE"},
      {DeviceMemoryLimit::Scope::AllLive, info.globalMemoryBytes, "CL_DEVICE_GLOBAL_MEM_SIZE"}};
  if (info.type == DeviceType::Cpu) {
    for (DeviceMemoryLimit& limit : hostMemoryLimits()) limits.push_back(std::move(limit));
  }
  memoryBudget = DeviceMemoryBudget::create(info.name, std::move(limits));
}

std::shared_ptr<DeviceContext> createDeviceContext(cl_platform_id platform, cl_device_id device,
                                                   DeviceInfo info) {
  const cl_context_properties props[] = {CL_CONTEXT_PLATFORM,
                                         reinterpret_cast<cl_context_properties>(platform), 0};
  cl_int err = CL_SUCCESS;
  Context context = Context::adopt(clCreateContext(props, 1, &device, nullptr, nullptr, &err));
  check(err, "clCreateContext", info.name);
  Queue queue = Queue::adopt(clCreateCommandQueue(context.get(), device, CL_QUEUE_PROFILING_ENABLE, &err));
  check(err, "clCreateCommandQueue", info.name);
  DeviceRef ref;
  check(DeviceRef::retain(device, ref), "clRetainDevice", info.name);
  return std::make_shared<DeviceContext>(std::move(info), platform, std::move(ref), std::move(context),
                                         std::move(queue));
}

}  // namespace strand::opencl
