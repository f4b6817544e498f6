// The Vulkan CommandList: one primary command buffer with its own pool,
// fence, descriptor pools, staging arena and timestamp query pools, so any
// number of lists from one backend can be in flight at once (frames in
// flight). Recording is single-threaded per list; submission to the shared
// queue is serialised by DeviceContext::queueMutex().
//
// Ordering: transfers (upload, download, fill) are fenced automatically
// against the commands before and after them (transfer <-> compute pipeline
// barriers); dispatch after dispatch is ordered only by barrier(), which
// stages call between dependent dispatches.
#pragma once

#include <chrono>
#include <cstddef>
#include <memory>
#include <string>
#include <vector>

#include "strand/backend.hpp"
#include "vulkan/vulkan_buffer.hpp"
#include "vulkan/vulkan_device.hpp"
#include "vulkan/vulkan_handles.hpp"
#include "vulkan/vulkan_program_cache.hpp"
#include "vulkan/vulkan_staging.hpp"

namespace strand::vulkan {

class VulkanCommandList final : public CommandList {
 public:
  VulkanCommandList(std::shared_ptr<DeviceContext> context, std::shared_ptr<ProgramCache> programs);
  // Waits for an in-flight submission (without filling downloads) so no
  // object the GPU still uses is destroyed.
  ~VulkanCommandList() override;

  void upload(const Buffer& dst, const void* src, std::size_t bytes) override;
  void fill(const Buffer& dst, std::uint32_t value) override;
  void dispatch(const Dispatch& d) override;
  void hostTask(std::function<void()> task) override;  // throws Internal: CPU-only
  void barrier() override;
  void download(const Buffer& src, void* dst, std::size_t bytes) override;
  void beginTimer(const std::string& label) override;
  void endTimer() override;
  // Non-blocking. Throws Internal when already submitted or a timer is open.
  void submit() override;
  // Polls the fence. Throws Internal before submit().
  bool ready() override;
  // Blocks until the fence, then fills the downloads and reads the timers.
  // A second call returns at once. Throws Internal before submit().
  void wait() override;
  std::vector<Timing> timings() const override;
  // Re-arms the list (waiting first if it is still in flight); staging
  // memory, descriptor and query pools are kept for reuse.
  void reset() override;

 private:
  // Failed: ending or submitting the command buffer failed; only reset() helps.
  enum class State { Recording, Submitted, Complete, Failed };

  struct Scope {
    std::string label;
    std::uint32_t begin = 0;  // query index
    std::uint32_t end = 0;
  };
  struct PendingDownload {
    const std::byte* staging;
    void* dst;
    std::size_t bytes;
  };

  void requireRecording(const char* op) const;
  void requireSubmitted(const char* op) const;
  const DeviceBuffer& deviceBuffer(const Buffer& buffer, const char* op, std::size_t index = 0) const;
  void begin();
  void beforeTransfer();
  void afterTransfer();
  void beforeDispatch();
  std::uint32_t writeTimestamp();
  VkDescriptorSet allocateDescriptorSet(VkDescriptorSetLayout layout, std::uint32_t buffers);
  void readTimings();

  std::shared_ptr<DeviceContext> context_;  // declared first: destroyed last
  std::shared_ptr<ProgramCache> programs_;  // pipelines outlive the command buffer
  CommandPoolHandle pool_;
  VkCommandBuffer commands_ = VK_NULL_HANDLE;  // freed with pool_
  FenceHandle fence_;
  StagingArena staging_;
  std::vector<DescriptorPoolHandle> descriptorPools_;
  std::size_t descriptorPool_ = 0;  // pool allocations currently come from
  std::vector<QueryPoolHandle> queryPools_;
  std::uint32_t queriesUsed_ = 0;
  bool hostClock_ = false;  // timestampValidBits == 0: see readTimings()
  std::uint64_t timestampMask_ = 0;

  State state_ = State::Recording;
  bool fencePending_ = false;     // submitted since the fence was last reset
  bool transferPending_ = false;  // a transfer since the last barrier towards compute
  bool workPending_ = false;      // any command since the last barrier towards transfers
  std::vector<Scope> scopes_;
  std::vector<std::size_t> openScopes_;
  std::vector<Timing> timings_;
  std::vector<PendingDownload> downloads_;
  std::vector<Buffer> keepAlive_;  // buffers the recorded commands use
  std::chrono::steady_clock::time_point submittedAt_;
  std::chrono::steady_clock::time_point completedAt_;
  bool completionSeen_ = false;
};

}  // namespace strand::vulkan
