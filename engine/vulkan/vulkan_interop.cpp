#include "strand/vulkan_interop.hpp"

#include "vulkan/vulkan_backend_impl.hpp"
#include "vulkan/vulkan_device.hpp"

namespace strand::vulkan {

std::unique_ptr<Backend> wrap(const NativeHandles& handles) {
  return std::make_unique<VulkanBackend>(DeviceContext::wrap(
      handles.instance, handles.physicalDevice, handles.device, handles.queue, handles.queueFamilyIndex));
}

}  // namespace strand::vulkan
