// Instance, physical-device queries, logical device and queue: everything the
// rest of the Vulkan backend shares. A DeviceContext is held through
// shared_ptr by the backend, its buffers, command lists and program cache, so
// the device outlives the last object created on it.
#pragma once

#include <vulkan/vulkan.h>

#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "core/device_memory_budget.hpp"
#include "strand/backend.hpp"

namespace strand::vulkan {

// A VkInstance this backend created (destroyed with this object, validation
// messenger included) or one a caller lent through wrap() (never destroyed).
class Instance {
 public:
  // apiVersion is the highest the loader offers, at least 1.1 and at most the
  // version of these headers. Enables VK_LAYER_KHRONOS_validation when
  // STRAND_VULKAN_VALIDATION=1 and the layer is installed. Throws
  // BackendUnavailable when no driver is installed or the loader is 1.0 only.
  static Instance create();
  static Instance borrow(VkInstance instance) noexcept;

  Instance() = default;
  ~Instance();
  Instance(const Instance&) = delete;
  Instance& operator=(const Instance&) = delete;
  Instance(Instance&& other) noexcept;
  Instance& operator=(Instance&& other) noexcept;

  VkInstance get() const noexcept { return instance_; }
  // vkEnumeratePhysicalDevices, in driver order (DeviceInfo::index).
  std::vector<VkPhysicalDevice> physicalDevices() const;

 private:
  void reset() noexcept;
  VkInstance instance_ = VK_NULL_HANDLE;
  VkDebugUtilsMessengerEXT messenger_ = VK_NULL_HANDLE;
  bool owned_ = false;
};

// What one physical device offers, from its own queries.
struct PhysicalDeviceSupport {
  bool usable = false;  // Vulkan >= 1.1 with a compute queue
  std::string whyNot;   // set when !usable
  DeviceInfo info;
  VkPhysicalDeviceProperties properties{};
  VkPhysicalDeviceMemoryProperties memory{};
  std::uint32_t queueFamily = 0;  // the compute family chosen
  std::uint32_t timestampValidBits = 0;
  VkDeviceSize maxMemoryAllocationSize = 0;  // VkPhysicalDeviceMaintenance3Properties (core 1.1)

  // Optional capabilities, enabled on the devices create() makes.
  bool shaderInt16 = false;
  bool shaderInt64 = false;
  bool shaderFloat64 = false;
  bool storageBuffer16BitAccess = false;
  bool float16Int8Available = false;  // the features struct may be chained
  bool float16Int8Extension = false;  // VK_KHR_shader_float16_int8 needed (device < 1.2)
  bool shaderFloat16 = false;
  bool shaderInt8 = false;
  bool atomicFloatExtension = false;  // VK_EXT_shader_atomic_float present
  bool shaderBufferFloat32Atomics = false;
  bool shaderBufferFloat32AtomicAdd = false;
  bool portabilitySubset = false;  // VK_KHR_portability_subset must be enabled
};

// Queries one physical device; index becomes DeviceInfo::index. For a device
// of Vulkan 1.0 only the basic facts are filled and usable is false.
PhysicalDeviceSupport queryPhysicalDevice(VkPhysicalDevice device, int index);

// "1.3.238" from a VK_MAKE_API_VERSION value.
std::string versionString(std::uint32_t version);

class DeviceContext {
  struct Key {};  // only the factories below construct one

 public:
  // Creates an instance and a logical device with one compute queue on
  // physical device `index`. Throws BackendUnavailable for a missing or
  // unsuitable device.
  static std::shared_ptr<DeviceContext> create(int index);
  // Uses the caller's handles and never destroys them. Throws
  // InvalidArgument when queueFamily has no compute support.
  static std::shared_ptr<DeviceContext> wrap(VkInstance instance, VkPhysicalDevice physicalDevice,
                                             VkDevice device, VkQueue queue, std::uint32_t queueFamily);

  DeviceContext(Key, Instance instance, VkPhysicalDevice physicalDevice, PhysicalDeviceSupport support);
  ~DeviceContext();
  DeviceContext(const DeviceContext&) = delete;
  DeviceContext& operator=(const DeviceContext&) = delete;

  VkInstance instance() const noexcept { return instance_.get(); }
  VkPhysicalDevice physicalDevice() const noexcept { return physical_; }
  VkDevice device() const noexcept { return device_; }
  VkQueue queue() const noexcept { return queue_; }
  std::uint32_t queueFamily() const noexcept { return support_.queueFamily; }
  std::uint32_t timestampValidBits() const noexcept { return support_.timestampValidBits; }
  float timestampPeriod() const noexcept { return support_.properties.limits.timestampPeriod; }
  const VkPhysicalDeviceLimits& limits() const noexcept { return support_.properties.limits; }
  const DeviceInfo& info() const noexcept { return support_.info; }

  // Guards vkQueueSubmit: the queue is shared by every command list. After
  // wrap() the caller must not submit to the same queue from another thread
  // while a command list submits (Vulkan's external synchronisation rule).
  std::mutex& queueMutex() const noexcept { return queueMutex_; }

  // A memory type allowed by typeBits with every `required` flag, preferring
  // one that also has the `preferred` flags. Throws DeviceFailure when none.
  std::uint32_t memoryType(std::uint32_t typeBits, VkMemoryPropertyFlags required,
                           VkMemoryPropertyFlags preferred) const;
  VkMemoryPropertyFlags memoryFlags(std::uint32_t type) const noexcept {
    return support_.memory.memoryTypes[type].propertyFlags;
  }
  // maxMemoryAllocationSize and maxStorageBufferRange per buffer, the largest
  // device-local heap in all; checked before vkCreateBuffer.
  DeviceMemoryBudget& memoryBudget() const noexcept { return *memoryBudget_; }

 private:
  Instance instance_;  // declared first: destroyed after the device
  VkPhysicalDevice physical_ = VK_NULL_HANDLE;
  PhysicalDeviceSupport support_;
  VkDevice device_ = VK_NULL_HANDLE;
  bool ownsDevice_ = false;
  VkQueue queue_ = VK_NULL_HANDLE;
  mutable std::mutex queueMutex_;
  std::shared_ptr<DeviceMemoryBudget> memoryBudget_;
};

}  // namespace strand::vulkan
