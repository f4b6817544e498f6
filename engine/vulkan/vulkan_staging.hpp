// Per-command-list pool of host-visible staging memory. upload() copies the
// caller's bytes into a slice now; download() reads back through a slice
// after the fence. Slices are carved linearly from mapped chunks; reset()
// rewinds the chunks so the next frame reuses them without reallocating.
#pragma once

#include <cstddef>
#include <memory>
#include <vector>

#include "vulkan/vulkan_buffer.hpp"
#include "vulkan/vulkan_device.hpp"

namespace strand::vulkan {

class StagingArena {
 public:
  struct Slice {
    VkBuffer buffer = VK_NULL_HANDLE;
    VkDeviceSize offset = 0;
    std::byte* data = nullptr;  // mapped pointer of this slice
  };

  explicit StagingArena(std::shared_ptr<DeviceContext> context) : context_(std::move(context)) {}

  Slice allocate(std::size_t bytes);
  // Rewinds every chunk; slices handed out before are invalid afterwards.
  void reset() noexcept;
  void flush() const;       // before submit, for non-coherent memory
  void invalidate() const;  // after the fence, for non-coherent memory

 private:
  static constexpr std::size_t kChunkBytes = std::size_t{4} << 20;
  static constexpr std::size_t kAlignment = 256;  // >= any nonCoherentAtomSize / copy alignment in practice

  std::shared_ptr<DeviceContext> context_;
  std::vector<std::unique_ptr<HostBuffer>> chunks_;
  std::size_t chunk_ = 0;   // chunk being filled
  std::size_t cursor_ = 0;  // first free byte in it
  std::size_t used_ = 0;    // chunks touched since reset (flush/invalidate only those)
};

}  // namespace strand::vulkan
