// The Vulkan Backend object, shared by create() (which owns its device) and
// wrap() (which borrows the caller's).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "core/device_memory_budget.hpp"
#include "strand/backend.hpp"
#include "vulkan/vulkan_device.hpp"
#include "vulkan/vulkan_program_cache.hpp"

namespace strand::vulkan {

class VulkanBackend final : public Backend, public HasDeviceMemoryBudget {
 public:
  explicit VulkanBackend(std::shared_ptr<DeviceContext> context);

  const DeviceInfo& info() const override { return context_->info(); }
  // Device-local storage buffer; bytes == 0 throws InvalidArgument.
  Buffer createBuffer(std::size_t bytes) override;
  std::unique_ptr<CommandList> createCommandList() override;
  void compile(const std::string& program, const std::string& entry,
               std::array<std::uint32_t, 2> local) override;
  std::vector<std::string> programEntries() const override;
  bool owns(const Buffer& buffer) const override;
  const std::shared_ptr<DeviceContext>& context() const { return context_; }
  const DeviceMemoryBudget& memoryBudget() const override { return context_->memoryBudget(); }

 private:
  std::shared_ptr<DeviceContext> context_;
  std::shared_ptr<ProgramCache> programs_;
};

}  // namespace strand::vulkan
