// Move-only RAII owners for Vulkan objects that belong to a VkDevice. Each
// owner destroys its handle with the matching vkDestroy*/vkFree* call; the
// device itself must outlive it (every owner of these sits next to a
// shared_ptr<DeviceContext> declared before it, so it is destroyed first).
#pragma once

#include <vulkan/vulkan.h>

#include <utility>

namespace strand::vulkan {

template <typename T, void (*Destroy)(VkDevice, T, const VkAllocationCallbacks*)>
class DeviceHandle {
 public:
  DeviceHandle() = default;
  DeviceHandle(VkDevice device, T handle) noexcept : device_(device), handle_(handle) {}
  ~DeviceHandle() { reset(); }

  DeviceHandle(const DeviceHandle&) = delete;
  DeviceHandle& operator=(const DeviceHandle&) = delete;
  DeviceHandle(DeviceHandle&& other) noexcept
      : device_(other.device_), handle_(std::exchange(other.handle_, T{VK_NULL_HANDLE})) {}
  DeviceHandle& operator=(DeviceHandle&& other) noexcept {
    if (this != &other) {
      reset();
      device_ = other.device_;
      handle_ = std::exchange(other.handle_, T{VK_NULL_HANDLE});
    }
    return *this;
  }

  T get() const noexcept { return handle_; }
  explicit operator bool() const noexcept { return handle_ != T{VK_NULL_HANDLE}; }

  void reset() noexcept {
    if (handle_ != T{VK_NULL_HANDLE}) Destroy(device_, handle_, nullptr);
    handle_ = T{VK_NULL_HANDLE};
  }

 private:
  VkDevice device_ = VK_NULL_HANDLE;
  T handle_ = T{VK_NULL_HANDLE};
};

using BufferHandle = DeviceHandle<VkBuffer, vkDestroyBuffer>;
using MemoryHandle = DeviceHandle<VkDeviceMemory, vkFreeMemory>;
using ShaderModuleHandle = DeviceHandle<VkShaderModule, vkDestroyShaderModule>;
using DescriptorSetLayoutHandle = DeviceHandle<VkDescriptorSetLayout, vkDestroyDescriptorSetLayout>;
using PipelineLayoutHandle = DeviceHandle<VkPipelineLayout, vkDestroyPipelineLayout>;
using PipelineHandle = DeviceHandle<VkPipeline, vkDestroyPipeline>;
using DescriptorPoolHandle = DeviceHandle<VkDescriptorPool, vkDestroyDescriptorPool>;
using CommandPoolHandle = DeviceHandle<VkCommandPool, vkDestroyCommandPool>;
using FenceHandle = DeviceHandle<VkFence, vkDestroyFence>;
using QueryPoolHandle = DeviceHandle<VkQueryPool, vkDestroyQueryPool>;

}  // namespace strand::vulkan
