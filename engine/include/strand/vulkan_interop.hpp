// Running Strand on a Vulkan device the application already owns (VkFFT's
// "caller owns the native handles" model): wrap() builds a Backend on the
// caller's instance, device and queue. The backend creates and destroys only
// its own objects (buffers, pipelines, pools, fences); the handles below are
// never destroyed and must outlive the backend and everything made from it.
//
// Requirements on the caller's handles: a Vulkan >= 1.1 instance and device,
// a queue of a family with compute support. DeviceInfo reports what the
// physical device offers; shaders needing optional features (fp16, fp64,
// float atomics) work only if the caller enabled them at vkCreateDevice. The
// caller must not submit to the same queue from another thread while a
// Strand command list submits (Vulkan's external synchronisation of queues).
#pragma once

#include <vulkan/vulkan.h>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "strand/backend.hpp"

namespace strand::vulkan {

// The backend factory (also declared in engine/vulkan/vulkan_backend.hpp).
// enumerate() lists Vulkan >= 1.1 devices with a compute queue, never throws,
// and when it returns empty sets *why (e.g. "vulkan: vkCreateInstance:
// VK_ERROR_INCOMPATIBLE_DRIVER (...)"). DeviceInfo::index is the physical
// device index; create() throws BackendUnavailable for an index not listed.
std::vector<DeviceInfo> enumerate(std::string* why);
std::unique_ptr<Backend> create(int index);

struct NativeHandles {
  VkInstance instance = VK_NULL_HANDLE;
  VkPhysicalDevice physicalDevice = VK_NULL_HANDLE;
  VkDevice device = VK_NULL_HANDLE;
  VkQueue queue = VK_NULL_HANDLE;
  std::uint32_t queueFamilyIndex = 0;
};

// Throws InvalidArgument for a null handle or a queue family without compute,
// BackendUnavailable for a device below Vulkan 1.1.
std::unique_ptr<Backend> wrap(const NativeHandles& handles);

// Device buffers without a copy. wrapBuffer() hands the caller's VkBuffer
// (of `backend`'s VkDevice, created with STORAGE_BUFFER usage, and
// TRANSFER_SRC / TRANSFER_DST where it is read back or filled) to the engine
// as a strand::Buffer of `bytes` bytes; Strand never frees it, so it must
// outlive every copy of the Buffer. nativeBuffer() gives the VkBuffer behind
// any Vulkan Buffer (the engine's own ones too: they stay valid while a copy
// of the Buffer is held). Both throw InvalidArgument for a buffer or backend
// of another API, a null handle or bytes == 0.
Buffer wrapBuffer(Backend& backend, VkBuffer buffer, VkDeviceSize bytes);
VkBuffer nativeBuffer(const Buffer& buffer);

}  // namespace strand::vulkan
