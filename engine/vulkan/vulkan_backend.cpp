#include "vulkan/vulkan_backend.hpp"

#include <exception>
#include <utility>

#include "gpu/embedded_programs.hpp"
#include "vulkan/vulkan_backend_impl.hpp"
#include "vulkan/vulkan_buffer.hpp"
#include "vulkan/vulkan_command_list.hpp"

namespace strand::vulkan {

VulkanBackend::VulkanBackend(std::shared_ptr<DeviceContext> context)
    : context_(std::move(context)), programs_(std::make_shared<ProgramCache>(context_)) {}

Buffer VulkanBackend::createBuffer(std::size_t bytes) {
  return Buffer(std::make_shared<DeviceBuffer>(context_, bytes));
}

std::unique_ptr<CommandList> VulkanBackend::createCommandList() {
  return std::make_unique<VulkanCommandList>(context_, programs_);
}

void VulkanBackend::compile(const std::string& program, const std::string& entry,
                            std::array<std::uint32_t, 2> local) {
  programs_->compile(program, entry, local);
}

std::vector<std::string> VulkanBackend::programEntries() const {
  std::vector<std::string> names;
  for (const gpu::ProgramEntry& e : gpu::programEntryTable()) {
    names.push_back(std::string(e.program) + "/" + e.entry);
  }
  return names;
}

bool VulkanBackend::owns(const Buffer& buffer) const {
  const auto* b = dynamic_cast<const DeviceBuffer*>(buffer.impl());
  return b != nullptr && b->context() == context_.get();
}

std::vector<DeviceInfo> enumerate(std::string* why) {
  auto fail = [why](const std::string& reason) {
    if (why != nullptr) *why = reason;
    return std::vector<DeviceInfo>{};
  };
  try {
    const Instance instance = Instance::create();
    const std::vector<VkPhysicalDevice> physical = instance.physicalDevices();
    if (physical.empty()) return fail("vulkan: vkEnumeratePhysicalDevices: no Vulkan physical devices");
    std::vector<DeviceInfo> devices;
    std::string skipped;
    for (std::size_t i = 0; i < physical.size(); ++i) {
      PhysicalDeviceSupport support = queryPhysicalDevice(physical[i], static_cast<int>(i));
      if (support.usable) {
        devices.push_back(std::move(support.info));
      } else {
        skipped += (skipped.empty() ? "" : "; ") + support.info.name + ": " + support.whyNot;
      }
    }
    if (devices.empty()) return fail("vulkan: no usable device (" + skipped + ")");
    return devices;
  } catch (const std::exception& e) {
    return fail(e.what());
  } catch (...) {
    return fail("vulkan: unknown failure while enumerating devices");
  }
}

std::unique_ptr<Backend> create(int index) {
  return std::make_unique<VulkanBackend>(DeviceContext::create(index));
}

}  // namespace strand::vulkan
