#include "vulkan/vulkan_buffer.hpp"

#include <string>
#include <utility>

#include "vulkan/vulkan_check.hpp"

namespace strand::vulkan {

namespace {

struct Allocation {
  DeviceMemoryReservation reservation;
  BufferHandle buffer;
  MemoryHandle memory;
  VkMemoryPropertyFlags flags = 0;
};

Allocation allocate(const DeviceContext& context, VkDeviceSize bytes, VkBufferUsageFlags usage,
                    VkMemoryPropertyFlags required, VkMemoryPropertyFlags preferred, const char* what) {
  const VkDevice device = context.device();
  Allocation a;
  const bool storage = (usage & VK_BUFFER_USAGE_STORAGE_BUFFER_BIT) != 0;
  a.reservation = context.memoryBudget().reserve(
      bytes, storage ? DeviceMemoryBudget::Use::Storage : DeviceMemoryBudget::Use::Staging,
      std::string("vulkan: ") + what);

  VkBufferCreateInfo info{};
  info.sType = VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO;
  info.size = bytes;
  info.usage = usage;
  info.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
  VkBuffer buffer = VK_NULL_HANDLE;
  check(vkCreateBuffer(device, &info, nullptr, &buffer), "vkCreateBuffer",
        std::string(what) + " of " + std::to_string(bytes) + " bytes");
  a.buffer = BufferHandle(device, buffer);

  VkMemoryRequirements requirements{};
  vkGetBufferMemoryRequirements(device, buffer, &requirements);
  const std::uint32_t type = context.memoryType(requirements.memoryTypeBits, required, preferred);
  a.flags = context.memoryFlags(type);

  VkMemoryAllocateInfo alloc{};
  alloc.sType = VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO;
  alloc.allocationSize = requirements.size;
  alloc.memoryTypeIndex = type;
  VkDeviceMemory memory = VK_NULL_HANDLE;
  check(vkAllocateMemory(device, &alloc, nullptr, &memory), "vkAllocateMemory",
        std::string(what) + " of " + std::to_string(requirements.size) + " bytes");
  a.memory = MemoryHandle(device, memory);
  check(vkBindBufferMemory(device, buffer, memory, 0), "vkBindBufferMemory");
  return a;
}

}  // namespace

DeviceBuffer::DeviceBuffer(std::shared_ptr<DeviceContext> context, std::size_t size)
    : context_(std::move(context)) {
  require(size > 0, ErrorCode::InvalidArgument, "vulkan: createBuffer", "buffer size must be > 0");
  const VkDeviceSize rounded = (static_cast<VkDeviceSize>(size) + 3) & ~VkDeviceSize{3};
  Allocation a = allocate(*context_, rounded,
                          VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_SRC_BIT |
                              VK_BUFFER_USAGE_TRANSFER_DST_BIT,
                          0, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT, "device buffer");
  reservation_ = std::move(a.reservation);
  memory_ = std::move(a.memory);
  buffer_ = std::move(a.buffer);
  bytes = size;
}

DeviceBuffer::DeviceBuffer(std::shared_ptr<DeviceContext> context, VkBuffer borrowed, std::size_t size)
    : context_(std::move(context)), borrowed_(borrowed) {
  require(borrowed != VK_NULL_HANDLE, ErrorCode::InvalidArgument, "vulkan: wrapBuffer", "VkBuffer is null");
  require(size > 0, ErrorCode::InvalidArgument, "vulkan: wrapBuffer", "buffer size must be > 0");
  bytes = size;
}

HostBuffer::HostBuffer(std::shared_ptr<DeviceContext> context, std::size_t bytes)
    : context_(std::move(context)), bytes_(bytes) {
  require(bytes > 0, ErrorCode::Internal, "vulkan: staging buffer", "staging size must be > 0");
  Allocation a =
      allocate(*context_, bytes, VK_BUFFER_USAGE_TRANSFER_SRC_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT,
               VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT, VK_MEMORY_PROPERTY_HOST_COHERENT_BIT, "staging buffer");
  coherent_ = (a.flags & VK_MEMORY_PROPERTY_HOST_COHERENT_BIT) != 0;
  void* mapped = nullptr;
  check(vkMapMemory(context_->device(), a.memory.get(), 0, VK_WHOLE_SIZE, 0, &mapped), "vkMapMemory");
  mapped_ = static_cast<std::byte*>(mapped);
  reservation_ = std::move(a.reservation);
  memory_ = std::move(a.memory);
  buffer_ = std::move(a.buffer);
}

HostBuffer::~HostBuffer() {
  if (mapped_ != nullptr) vkUnmapMemory(context_->device(), memory_.get());
}

void HostBuffer::flush() const {
  if (coherent_) return;
  VkMappedMemoryRange range{};
  range.sType = VK_STRUCTURE_TYPE_MAPPED_MEMORY_RANGE;
  range.memory = memory_.get();
  range.offset = 0;
  range.size = VK_WHOLE_SIZE;
  check(vkFlushMappedMemoryRanges(context_->device(), 1, &range), "vkFlushMappedMemoryRanges");
}

void HostBuffer::invalidate() const {
  if (coherent_) return;
  VkMappedMemoryRange range{};
  range.sType = VK_STRUCTURE_TYPE_MAPPED_MEMORY_RANGE;
  range.memory = memory_.get();
  range.offset = 0;
  range.size = VK_WHOLE_SIZE;
  check(vkInvalidateMappedMemoryRanges(context_->device(), 1, &range), "vkInvalidateMappedMemoryRanges");
}

}  // namespace strand::vulkan
