#include "vulkan/vulkan_staging.hpp"

#include <algorithm>

namespace strand::vulkan {

StagingArena::Slice StagingArena::allocate(std::size_t bytes) {
  const std::size_t size = std::max<std::size_t>(bytes, 1);
  // Take the first chunk, from the current one on, with room for the slice.
  while (chunk_ < chunks_.size()) {
    const std::size_t offset = (cursor_ + kAlignment - 1) / kAlignment * kAlignment;
    if (offset + size <= chunks_[chunk_]->size()) {
      cursor_ = offset + size;
      used_ = std::max(used_, chunk_ + 1);
      const HostBuffer& chunk = *chunks_[chunk_];
      return Slice{chunk.handle(), offset, chunk.data() + offset};
    }
    ++chunk_;
    cursor_ = 0;
  }
  chunks_.push_back(std::make_unique<HostBuffer>(context_, std::max(kChunkBytes, size)));
  chunk_ = chunks_.size() - 1;
  cursor_ = size;
  used_ = chunks_.size();
  const HostBuffer& chunk = *chunks_.back();
  return Slice{chunk.handle(), 0, chunk.data()};
}

void StagingArena::reset() noexcept {
  chunk_ = 0;
  cursor_ = 0;
  used_ = 0;
}

void StagingArena::flush() const {
  for (std::size_t i = 0; i < used_; ++i) chunks_[i]->flush();
}

void StagingArena::invalidate() const {
  for (std::size_t i = 0; i < used_; ++i) chunks_[i]->invalidate();
}

}  // namespace strand::vulkan
