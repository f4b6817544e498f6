// Vulkan buffers: the device-local storage buffers behind strand::Buffer and
// the host-visible, persistently mapped buffers command lists stage uploads
// and downloads through. One VkDeviceMemory per buffer (images are few and
// large, so per-buffer allocations stay far below maxMemoryAllocationCount).
#pragma once

#include <cstddef>
#include <memory>

#include "core/device_memory_budget.hpp"
#include "strand/backend.hpp"
#include "vulkan/vulkan_device.hpp"
#include "vulkan/vulkan_handles.hpp"

namespace strand::vulkan {

// Device-local buffer with usage STORAGE | TRANSFER_SRC | TRANSFER_DST. The
// VkBuffer is rounded up to a multiple of 4 bytes so fill() covers every
// byte; Impl::bytes stays the size asked for. A borrowed buffer
// (vulkan::wrapBuffer) holds the caller's VkBuffer and frees nothing.
class DeviceBuffer final : public Buffer::Impl {
 public:
  // Throws InvalidArgument for bytes == 0, DeviceFailure when allocation fails.
  DeviceBuffer(std::shared_ptr<DeviceContext> context, std::size_t size);
  // The caller's buffer of `size` bytes; it must outlive every copy.
  DeviceBuffer(std::shared_ptr<DeviceContext> context, VkBuffer borrowed, std::size_t size);

  VkBuffer handle() const noexcept { return borrowed_ != VK_NULL_HANDLE ? borrowed_ : buffer_.get(); }
  const DeviceContext* context() const noexcept { return context_.get(); }

 private:
  std::shared_ptr<DeviceContext> context_;  // declared first: destroyed last
  DeviceMemoryReservation reservation_;     // released after the memory
  MemoryHandle memory_;
  BufferHandle buffer_;
  VkBuffer borrowed_ = VK_NULL_HANDLE;
};

// Host-visible staging buffer (TRANSFER_SRC | TRANSFER_DST), mapped for its
// whole life. Prefers HOST_COHERENT memory; flush()/invalidate() cover the
// case where only non-coherent memory exists.
class HostBuffer {
 public:
  HostBuffer(std::shared_ptr<DeviceContext> context, std::size_t bytes);
  ~HostBuffer();
  HostBuffer(const HostBuffer&) = delete;
  HostBuffer& operator=(const HostBuffer&) = delete;

  VkBuffer handle() const noexcept { return buffer_.get(); }
  std::byte* data() const noexcept { return mapped_; }
  std::size_t size() const noexcept { return bytes_; }
  // Host writes -> device (before submit) and device writes -> host (after the fence).
  void flush() const;
  void invalidate() const;

 private:
  std::shared_ptr<DeviceContext> context_;
  DeviceMemoryReservation reservation_;  // released after the memory
  MemoryHandle memory_;
  BufferHandle buffer_;
  std::size_t bytes_ = 0;
  std::byte* mapped_ = nullptr;
  bool coherent_ = true;
};

}  // namespace strand::vulkan
