#include "vulkan/vulkan_command_list.hpp"

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <limits>
#include <utility>

#include "vulkan/vulkan_check.hpp"

namespace strand::vulkan {

namespace {

constexpr std::uint32_t kQueriesPerPool = 64;
constexpr std::uint32_t kSetsPerPool = 64;
constexpr std::uint32_t kBuffersPerSet = 8;  // pool sizing: typical dispatches bind 2..8 buffers

constexpr VkPipelineStageFlags kWorkStages =
    VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT;
constexpr VkAccessFlags kWorkWrites = VK_ACCESS_SHADER_WRITE_BIT | VK_ACCESS_TRANSFER_WRITE_BIT;
constexpr VkAccessFlags kWorkAccess = VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT |
                                      VK_ACCESS_TRANSFER_READ_BIT | VK_ACCESS_TRANSFER_WRITE_BIT;

void memoryBarrier(VkCommandBuffer commands, VkPipelineStageFlags srcStages, VkAccessFlags srcAccess,
                   VkPipelineStageFlags dstStages, VkAccessFlags dstAccess) {
  VkMemoryBarrier barrier{};
  barrier.sType = VK_STRUCTURE_TYPE_MEMORY_BARRIER;
  barrier.srcAccessMask = srcAccess;
  barrier.dstAccessMask = dstAccess;
  vkCmdPipelineBarrier(commands, srcStages, dstStages, 0, 1, &barrier, 0, nullptr, 0, nullptr);
}

std::uint32_t groupCount(std::uint32_t global, std::uint32_t local) {
  return static_cast<std::uint32_t>((std::uint64_t{global} + local - 1) / local);
}

}  // namespace

VulkanCommandList::VulkanCommandList(std::shared_ptr<DeviceContext> context,
                                     std::shared_ptr<ProgramCache> programs)
    : context_(std::move(context)), programs_(std::move(programs)), staging_(context_) {
  const VkDevice device = context_->device();

  VkCommandPoolCreateInfo poolInfo{};
  poolInfo.sType = VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO;
  poolInfo.queueFamilyIndex = context_->queueFamily();
  VkCommandPool pool = VK_NULL_HANDLE;
  check(vkCreateCommandPool(device, &poolInfo, nullptr, &pool), "vkCreateCommandPool");
  pool_ = CommandPoolHandle(device, pool);

  VkCommandBufferAllocateInfo allocInfo{};
  allocInfo.sType = VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO;
  allocInfo.commandPool = pool;
  allocInfo.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
  allocInfo.commandBufferCount = 1;
  check(vkAllocateCommandBuffers(device, &allocInfo, &commands_), "vkAllocateCommandBuffers");

  VkFenceCreateInfo fenceInfo{};
  fenceInfo.sType = VK_STRUCTURE_TYPE_FENCE_CREATE_INFO;
  VkFence fence = VK_NULL_HANDLE;
  check(vkCreateFence(device, &fenceInfo, nullptr, &fence), "vkCreateFence");
  fence_ = FenceHandle(device, fence);

  const std::uint32_t bits = context_->timestampValidBits();
  hostClock_ = bits == 0;
  timestampMask_ = bits >= 64 ? ~std::uint64_t{0} : (std::uint64_t{1} << bits) - 1;
  begin();
}

VulkanCommandList::~VulkanCommandList() {
  if (state_ == State::Submitted) {
    const VkFence fence = fence_.get();
    vkWaitForFences(context_->device(), 1, &fence, VK_TRUE, std::numeric_limits<std::uint64_t>::max());
  }
}

void VulkanCommandList::begin() {
  VkCommandBufferBeginInfo info{};
  info.sType = VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO;
  info.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
  check(vkBeginCommandBuffer(commands_, &info), "vkBeginCommandBuffer");
}

void VulkanCommandList::requireRecording(const char* op) const {
  if (state_ != State::Recording) {
    throw Error(ErrorCode::Internal, std::string("vulkan: ") + op,
                "recording after submit() without reset()");
  }
}

void VulkanCommandList::requireSubmitted(const char* op) const {
  if (state_ == State::Recording) {
    throw Error(ErrorCode::Internal, std::string("vulkan: ") + op, "the command list was not submitted");
  }
  if (state_ == State::Failed) {
    throw Error(ErrorCode::Internal, std::string("vulkan: ") + op,
                "submit() failed; reset() the command list");
  }
}

const DeviceBuffer& VulkanCommandList::deviceBuffer(const Buffer& buffer, const char* op,
                                                    std::size_t index) const {
  const std::string where = std::string("vulkan: ") + op;
  require(static_cast<bool>(buffer), ErrorCode::InvalidArgument, where,
          "buffer #" + std::to_string(index) + " is empty");
  const auto* b = dynamic_cast<const DeviceBuffer*>(buffer.impl());
  require(b != nullptr, ErrorCode::InvalidArgument, where,
          "buffer #" + std::to_string(index) + " was not created by a Vulkan backend");
  require(b->context() == context_.get(), ErrorCode::InvalidArgument, where,
          "buffer #" + std::to_string(index) + " belongs to another Vulkan backend");
  return *b;
}

// Transfers wait for every earlier dispatch and transfer (RAW, WAR, WAW).
void VulkanCommandList::beforeTransfer() {
  if (workPending_) {
    memoryBarrier(commands_, kWorkStages, kWorkWrites, VK_PIPELINE_STAGE_TRANSFER_BIT,
                  VK_ACCESS_TRANSFER_READ_BIT | VK_ACCESS_TRANSFER_WRITE_BIT);
    workPending_ = false;
  }
}

void VulkanCommandList::afterTransfer() {
  transferPending_ = true;
  workPending_ = true;
}

// Dispatches wait for every earlier transfer.
void VulkanCommandList::beforeDispatch() {
  if (transferPending_) {
    memoryBarrier(commands_, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT,
                  VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT,
                  VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT);
    transferPending_ = false;
  }
}

void VulkanCommandList::upload(const Buffer& dst, const void* src, std::size_t bytes) {
  requireRecording("upload");
  const DeviceBuffer& buffer = deviceBuffer(dst, "upload");
  require(bytes <= dst.bytes(), ErrorCode::InvalidArgument, "vulkan: upload",
          std::to_string(bytes) + " bytes into a buffer of " + std::to_string(dst.bytes()));
  if (bytes == 0) return;
  require(src != nullptr, ErrorCode::InvalidArgument, "vulkan: upload", "source is null");
  const StagingArena::Slice slice = staging_.allocate(bytes);
  std::memcpy(slice.data, src, bytes);
  beforeTransfer();
  const VkBufferCopy region{slice.offset, 0, bytes};
  vkCmdCopyBuffer(commands_, slice.buffer, buffer.handle(), 1, &region);
  afterTransfer();
  keepAlive_.push_back(dst);
}

void VulkanCommandList::fill(const Buffer& dst, std::uint32_t value) {
  requireRecording("fill");
  const DeviceBuffer& buffer = deviceBuffer(dst, "fill");
  beforeTransfer();
  // The VkBuffer is a multiple of 4 bytes, so WHOLE_SIZE covers every byte.
  vkCmdFillBuffer(commands_, buffer.handle(), 0, VK_WHOLE_SIZE, value);
  afterTransfer();
  keepAlive_.push_back(dst);
}

void VulkanCommandList::download(const Buffer& src, void* dst, std::size_t bytes) {
  requireRecording("download");
  const DeviceBuffer& buffer = deviceBuffer(src, "download");
  require(bytes <= src.bytes(), ErrorCode::InvalidArgument, "vulkan: download",
          std::to_string(bytes) + " bytes from a buffer of " + std::to_string(src.bytes()));
  if (bytes == 0) return;
  require(dst != nullptr, ErrorCode::InvalidArgument, "vulkan: download", "destination is null");
  const StagingArena::Slice slice = staging_.allocate(bytes);
  beforeTransfer();
  const VkBufferCopy region{0, slice.offset, bytes};
  vkCmdCopyBuffer(commands_, buffer.handle(), slice.buffer, 1, &region);
  afterTransfer();
  downloads_.push_back({slice.data, dst, bytes});
  keepAlive_.push_back(src);
}

void VulkanCommandList::dispatch(const Dispatch& d) {
  requireRecording("dispatch");
  const std::string name = d.program + "/" + d.entry;
  const std::string where = "vulkan: dispatch " + name;
  const VkPhysicalDeviceLimits& limits = context_->limits();
  require(d.buffers.size() <= limits.maxPerStageDescriptorStorageBuffers, ErrorCode::InvalidArgument, where,
          std::to_string(d.buffers.size()) + " buffers exceed maxPerStageDescriptorStorageBuffers " +
              std::to_string(limits.maxPerStageDescriptorStorageBuffers));
  require(d.scalars.size() <= limits.maxPushConstantsSize / 4, ErrorCode::InvalidArgument, where,
          std::to_string(d.scalars.size()) + " scalars need " + std::to_string(4 * d.scalars.size()) +
              " bytes of push constants; the device allows " + std::to_string(limits.maxPushConstantsSize));
  const auto bindings = static_cast<std::uint32_t>(d.buffers.size());
  const auto pushBytes = static_cast<std::uint32_t>(4 * d.scalars.size());

  // Validate everything before recording, so a throw leaves the list usable.
  std::vector<VkDescriptorBufferInfo> bufferInfos(bindings);
  for (std::uint32_t i = 0; i < bindings; ++i) {
    const DeviceBuffer& b = deviceBuffer(d.buffers[i], "dispatch", i);
    require(b.bytes <= limits.maxStorageBufferRange, ErrorCode::InvalidArgument, where,
            "buffer #" + std::to_string(i) + " of " + std::to_string(b.bytes) +
                " bytes exceeds maxStorageBufferRange " + std::to_string(limits.maxStorageBufferRange));
    bufferInfos[i] = VkDescriptorBufferInfo{b.handle(), 0, VK_WHOLE_SIZE};
  }
  const ComputePipeline& pipeline = programs_->pipeline(d.program, d.entry, d.local, bindings, pushBytes);
  const std::uint32_t groupsX = groupCount(d.global[0], d.local[0]);
  const std::uint32_t groupsY = groupCount(d.global[1], d.local[1]);
  require(groupsX <= limits.maxComputeWorkGroupCount[0] && groupsY <= limits.maxComputeWorkGroupCount[1],
          ErrorCode::InvalidArgument, where,
          std::to_string(groupsX) + "x" + std::to_string(groupsY) + " workgroups exceed the device's " +
              std::to_string(limits.maxComputeWorkGroupCount[0]) + "x" +
              std::to_string(limits.maxComputeWorkGroupCount[1]));

  VkDescriptorSet set = VK_NULL_HANDLE;
  if (bindings > 0) {
    set = allocateDescriptorSet(pipeline.setLayout.get(), bindings);
    std::vector<VkWriteDescriptorSet> writes(bindings);
    for (std::uint32_t i = 0; i < bindings; ++i) {
      writes[i].sType = VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET;
      writes[i].dstSet = set;
      writes[i].dstBinding = i;
      writes[i].descriptorCount = 1;
      writes[i].descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
      writes[i].pBufferInfo = &bufferInfos[i];
    }
    vkUpdateDescriptorSets(context_->device(), bindings, writes.data(), 0, nullptr);
  }

  beforeDispatch();
  vkCmdBindPipeline(commands_, VK_PIPELINE_BIND_POINT_COMPUTE, pipeline.pipeline.get());
  if (set != VK_NULL_HANDLE) {
    vkCmdBindDescriptorSets(commands_, VK_PIPELINE_BIND_POINT_COMPUTE, pipeline.layout.get(), 0, 1, &set, 0,
                            nullptr);
  }
  if (pushBytes > 0) {
    std::vector<std::uint32_t> words(d.scalars.size());
    std::transform(d.scalars.begin(), d.scalars.end(), words.begin(),
                   [](const ScalarArg& s) { return s.bits; });
    vkCmdPushConstants(commands_, pipeline.layout.get(), VK_SHADER_STAGE_COMPUTE_BIT, 0, pushBytes,
                       words.data());
  }
  if (groupsX > 0 && groupsY > 0) vkCmdDispatch(commands_, groupsX, groupsY, 1);
  workPending_ = true;
  keepAlive_.insert(keepAlive_.end(), d.buffers.begin(), d.buffers.end());
}

VkDescriptorSet VulkanCommandList::allocateDescriptorSet(VkDescriptorSetLayout layout,
                                                         std::uint32_t buffers) {
  const VkDevice device = context_->device();
  for (;;) {
    bool fresh = false;
    if (descriptorPool_ == descriptorPools_.size()) {
      VkDescriptorPoolSize size{};
      size.type = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
      size.descriptorCount = std::max(kSetsPerPool * kBuffersPerSet, buffers);
      VkDescriptorPoolCreateInfo info{};
      info.sType = VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO;
      info.maxSets = kSetsPerPool;
      info.poolSizeCount = 1;
      info.pPoolSizes = &size;
      VkDescriptorPool pool = VK_NULL_HANDLE;
      check(vkCreateDescriptorPool(device, &info, nullptr, &pool), "vkCreateDescriptorPool");
      descriptorPools_.emplace_back(device, pool);
      fresh = true;
    }
    VkDescriptorSetAllocateInfo info{};
    info.sType = VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO;
    info.descriptorPool = descriptorPools_[descriptorPool_].get();
    info.descriptorSetCount = 1;
    info.pSetLayouts = &layout;
    VkDescriptorSet set = VK_NULL_HANDLE;
    const VkResult result = vkAllocateDescriptorSets(device, &info, &set);
    if (result == VK_SUCCESS) return set;
    if ((result != VK_ERROR_OUT_OF_POOL_MEMORY && result != VK_ERROR_FRAGMENTED_POOL) || fresh) {
      throw resultError(result, "vkAllocateDescriptorSets");
    }
    ++descriptorPool_;  // this pool is full until reset(); move on to the next
  }
}

void VulkanCommandList::hostTask(std::function<void()> /*task*/) {
  throw Error(ErrorCode::Internal, "vulkan: hostTask", "hostTask is CPU-only");
}

void VulkanCommandList::barrier() {
  requireRecording("barrier");
  memoryBarrier(commands_, kWorkStages, kWorkWrites, kWorkStages, kWorkAccess);
  transferPending_ = false;
  workPending_ = false;
}

std::uint32_t VulkanCommandList::writeTimestamp() {
  const std::uint32_t query = queriesUsed_;
  const std::uint32_t poolIndex = query / kQueriesPerPool;
  if (poolIndex == queryPools_.size()) {
    VkQueryPoolCreateInfo info{};
    info.sType = VK_STRUCTURE_TYPE_QUERY_POOL_CREATE_INFO;
    info.queryType = VK_QUERY_TYPE_TIMESTAMP;
    info.queryCount = kQueriesPerPool;
    VkQueryPool pool = VK_NULL_HANDLE;
    check(vkCreateQueryPool(context_->device(), &info, nullptr, &pool), "vkCreateQueryPool");
    queryPools_.emplace_back(context_->device(), pool);
  }
  const VkQueryPool pool = queryPools_[poolIndex].get();
  // Each pool is reset in the command buffer before its first query of this recording.
  if (query % kQueriesPerPool == 0) vkCmdResetQueryPool(commands_, pool, 0, kQueriesPerPool);
  // BOTTOM_OF_PIPE: written once every earlier command has finished.
  vkCmdWriteTimestamp(commands_, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT, pool, query % kQueriesPerPool);
  ++queriesUsed_;
  return query;
}

void VulkanCommandList::beginTimer(const std::string& label) {
  requireRecording("beginTimer");
  Scope scope;
  scope.label = label;
  if (!hostClock_) scope.begin = writeTimestamp();
  scopes_.push_back(std::move(scope));
  openScopes_.push_back(scopes_.size() - 1);
}

void VulkanCommandList::endTimer() {
  requireRecording("endTimer");
  require(!openScopes_.empty(), ErrorCode::Internal, "vulkan: endTimer", "endTimer() without beginTimer()");
  Scope& scope = scopes_[openScopes_.back()];
  if (!hostClock_) scope.end = writeTimestamp();
  openScopes_.pop_back();
}

void VulkanCommandList::submit() {
  if (state_ != State::Recording) {
    throw Error(ErrorCode::Internal, "vulkan: submit", "submit() again without reset()");
  }
  require(openScopes_.empty(), ErrorCode::Internal, "vulkan: submit",
          "timer '" + (openScopes_.empty() ? std::string() : scopes_[openScopes_.back()].label) +
              "' was not ended");
  if (!downloads_.empty()) {
    memoryBarrier(commands_, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT,
                  VK_PIPELINE_STAGE_HOST_BIT, VK_ACCESS_HOST_READ_BIT);
  }
  state_ = State::Failed;  // until the submission went through
  check(vkEndCommandBuffer(commands_), "vkEndCommandBuffer");
  staging_.flush();

  VkSubmitInfo info{};
  info.sType = VK_STRUCTURE_TYPE_SUBMIT_INFO;
  info.commandBufferCount = 1;
  info.pCommandBuffers = &commands_;
  {
    std::lock_guard<std::mutex> lock(context_->queueMutex());
    submittedAt_ = std::chrono::steady_clock::now();
    check(vkQueueSubmit(context_->queue(), 1, &info, fence_.get()), "vkQueueSubmit");
  }
  fencePending_ = true;
  completionSeen_ = false;
  state_ = State::Submitted;
}

bool VulkanCommandList::ready() {
  requireSubmitted("ready");
  if (state_ == State::Complete) return true;
  const VkResult result = vkGetFenceStatus(context_->device(), fence_.get());
  if (result == VK_NOT_READY) return false;
  check(result, "vkGetFenceStatus");
  if (!completionSeen_) {
    completedAt_ = std::chrono::steady_clock::now();
    completionSeen_ = true;
  }
  return true;
}

void VulkanCommandList::wait() {
  requireSubmitted("wait");
  if (state_ == State::Complete) return;
  const VkFence fence = fence_.get();
  check(vkWaitForFences(context_->device(), 1, &fence, VK_TRUE, std::numeric_limits<std::uint64_t>::max()),
        "vkWaitForFences");
  if (!completionSeen_) {
    completedAt_ = std::chrono::steady_clock::now();
    completionSeen_ = true;
  }
  staging_.invalidate();
  for (const PendingDownload& d : downloads_) std::memcpy(d.dst, d.staging, d.bytes);
  readTimings();
  state_ = State::Complete;
}

void VulkanCommandList::readTimings() {
  timings_.clear();
  timings_.reserve(scopes_.size());
  if (hostClock_) {
    // The queue family reports timestampValidBits == 0, so there are no
    // device timestamps: every scope gets the host steady-clock time from
    // submit() to the moment the fence was seen signaled (an upper bound
    // on the scope, which includes queue latency and the other scopes).
    const double ms = std::chrono::duration<double, std::milli>(completedAt_ - submittedAt_).count();
    for (const Scope& scope : scopes_) timings_.push_back({scope.label, ms});
    return;
  }
  std::vector<std::uint64_t> ticks(queriesUsed_);
  for (std::uint32_t first = 0; first < queriesUsed_; first += kQueriesPerPool) {
    const std::uint32_t count = std::min(kQueriesPerPool, queriesUsed_ - first);
    check(vkGetQueryPoolResults(context_->device(), queryPools_[first / kQueriesPerPool].get(), 0, count,
                                count * sizeof(std::uint64_t), &ticks[first], sizeof(std::uint64_t),
                                VK_QUERY_RESULT_64_BIT | VK_QUERY_RESULT_WAIT_BIT),
          "vkGetQueryPoolResults");
  }
  const double nsPerTick = static_cast<double>(context_->timestampPeriod());
  for (const Scope& scope : scopes_) {
    // Masked difference: correct across one wrap of a narrow counter.
    const std::uint64_t elapsed =
        ((ticks[scope.end] & timestampMask_) - (ticks[scope.begin] & timestampMask_)) & timestampMask_;
    timings_.push_back({scope.label, static_cast<double>(elapsed) * nsPerTick / 1.0e6});
  }
}

std::vector<Timing> VulkanCommandList::timings() const {
  return timings_;
}

void VulkanCommandList::reset() {
  if (state_ == State::Submitted) wait();
  const VkDevice device = context_->device();
  if (fencePending_) {
    const VkFence fence = fence_.get();
    check(vkResetFences(device, 1, &fence), "vkResetFences");
    fencePending_ = false;
  }
  check(vkResetCommandPool(device, pool_.get(), 0), "vkResetCommandPool");
  for (std::size_t i = 0; i < descriptorPools_.size() && i <= descriptorPool_; ++i) {
    check(vkResetDescriptorPool(device, descriptorPools_[i].get(), 0), "vkResetDescriptorPool");
  }
  descriptorPool_ = 0;
  staging_.reset();
  queriesUsed_ = 0;
  scopes_.clear();
  openScopes_.clear();
  timings_.clear();
  downloads_.clear();
  keepAlive_.clear();
  transferPending_ = false;
  workPending_ = false;
  completionSeen_ = false;
  begin();
  state_ = State::Recording;
}

}  // namespace strand::vulkan
