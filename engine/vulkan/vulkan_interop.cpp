#include "strand/vulkan_interop.hpp"

#include "strand/error.hpp"
#include "vulkan/vulkan_backend_impl.hpp"
#include "vulkan/vulkan_buffer.hpp"
#include "vulkan/vulkan_device.hpp"

namespace strand::vulkan {

std::unique_ptr<Backend> wrap(const NativeHandles& handles) {
  return std::make_unique<VulkanBackend>(DeviceContext::wrap(
      handles.instance, handles.physicalDevice, handles.device, handles.queue, handles.queueFamilyIndex));
}

Buffer wrapBuffer(Backend& backend, VkBuffer buffer, VkDeviceSize bytes) {
  auto* vk = dynamic_cast<VulkanBackend*>(&backend);
  require(vk != nullptr, ErrorCode::InvalidArgument, "vulkan: wrapBuffer",
          std::string("the backend is ") + toString(backend.kind()) + ", not vulkan");
  return Buffer(std::make_shared<DeviceBuffer>(vk->context(), buffer, static_cast<std::size_t>(bytes)));
}

VkBuffer nativeBuffer(const Buffer& buffer) {
  require(static_cast<bool>(buffer), ErrorCode::InvalidArgument, "vulkan: nativeBuffer", "empty Buffer");
  const auto* b = dynamic_cast<const DeviceBuffer*>(buffer.impl());
  require(b != nullptr, ErrorCode::InvalidArgument, "vulkan: nativeBuffer",
          "buffer was not created by a Vulkan backend");
  return b->handle();
}

}  // namespace strand::vulkan
