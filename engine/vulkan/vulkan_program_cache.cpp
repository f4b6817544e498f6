#include "vulkan/vulkan_program_cache.hpp"

#include <utility>
#include <vector>

#include "gpu/embedded_programs.hpp"
#include "vulkan/vulkan_check.hpp"

namespace strand::vulkan {

namespace {

void checkLimits(const DeviceContext& context, const std::string& name, std::array<std::uint32_t, 2> local,
                 std::uint32_t bindings, std::uint32_t pushBytes) {
  const VkPhysicalDeviceLimits& limits = context.limits();
  const std::string where = "vulkan: dispatch " + name;
  require(local[0] >= 1 && local[1] >= 1, ErrorCode::InvalidArgument, where,
          "local size must be >= 1 on both axes");
  require(local[0] <= limits.maxComputeWorkGroupSize[0] && local[1] <= limits.maxComputeWorkGroupSize[1],
          ErrorCode::InvalidArgument, where,
          "local size " + std::to_string(local[0]) + "x" + std::to_string(local[1]) +
              " exceeds the device's " + std::to_string(limits.maxComputeWorkGroupSize[0]) + "x" +
              std::to_string(limits.maxComputeWorkGroupSize[1]));
  const std::uint64_t invocations = std::uint64_t{local[0]} * local[1];
  require(invocations <= limits.maxComputeWorkGroupInvocations, ErrorCode::InvalidArgument, where,
          "local size " + std::to_string(local[0]) + "x" + std::to_string(local[1]) + " = " +
              std::to_string(invocations) + " invocations exceeds maxComputeWorkGroupInvocations " +
              std::to_string(limits.maxComputeWorkGroupInvocations));
  require(pushBytes <= limits.maxPushConstantsSize, ErrorCode::InvalidArgument, where,
          std::to_string(pushBytes / 4) + " scalars need " + std::to_string(pushBytes) +
              " bytes of push constants; the device allows " + std::to_string(limits.maxPushConstantsSize));
  require(bindings <= limits.maxPerStageDescriptorStorageBuffers, ErrorCode::InvalidArgument, where,
          std::to_string(bindings) + " buffers exceed maxPerStageDescriptorStorageBuffers " +
              std::to_string(limits.maxPerStageDescriptorStorageBuffers));
}

}  // namespace

ProgramCache::ProgramCache(std::shared_ptr<DeviceContext> context) : context_(std::move(context)) {}

const ProgramCache::Shader& ProgramCache::shaderLocked(const std::string& program, const std::string& entry) {
  const std::string name = program + "/" + entry;
  auto it = shaders_.find(name);
  if (it != shaders_.end()) return *it->second;

  const gpu::EmbeddedProgram& blob = gpu::findSpirv(program, entry);  // Internal when not embedded
  auto shader = std::make_unique<Shader>();
  shader->interface = reflectSpirv(blob.data, blob.size, name);

  VkShaderModuleCreateInfo info{};
  info.sType = VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO;
  info.codeSize = blob.size;
  // The embedded array is alignas(4), so it may be read as SPIR-V words.
  info.pCode = reinterpret_cast<const std::uint32_t*>(blob.data);
  VkShaderModule module = VK_NULL_HANDLE;
  check(vkCreateShaderModule(context_->device(), &info, nullptr, &module), "vkCreateShaderModule", name);
  shader->module = ShaderModuleHandle(context_->device(), module);
  return *shaders_.emplace(name, std::move(shader)).first->second;
}

const ComputePipeline& ProgramCache::pipelineLocked(const std::string& program, const std::string& entry,
                                                    std::array<std::uint32_t, 2> local,
                                                    std::uint32_t bindings, std::uint32_t pushBytes) {
  const std::string name = program + "/" + entry;
  checkLimits(*context_, name, local, bindings, pushBytes);
  const Key key{program, entry, local[0], local[1], bindings, pushBytes};
  auto it = pipelines_.find(key);
  if (it != pipelines_.end()) return *it->second;

  const Shader& shader = shaderLocked(program, entry);
  const std::string where = "vulkan: dispatch " + name;
  require(bindings >= shader.interface.bindingCount, ErrorCode::InvalidArgument, where,
          std::to_string(bindings) + " buffers given; the shader binds " +
              std::to_string(shader.interface.bindingCount));
  require(pushBytes >= shader.interface.pushConstantBytes, ErrorCode::InvalidArgument, where,
          std::to_string(pushBytes / 4) + " scalars given; the shader reads " +
              std::to_string(shader.interface.pushConstantBytes) + " bytes of push constants");

  const VkDevice device = context_->device();
  auto p = std::make_unique<ComputePipeline>();
  p->bindingCount = bindings;
  p->pushConstantBytes = pushBytes;

  std::vector<VkDescriptorSetLayoutBinding> layoutBindings(bindings);
  for (std::uint32_t b = 0; b < bindings; ++b) {
    layoutBindings[b].binding = b;
    layoutBindings[b].descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
    layoutBindings[b].descriptorCount = 1;
    layoutBindings[b].stageFlags = VK_SHADER_STAGE_COMPUTE_BIT;
  }
  VkDescriptorSetLayoutCreateInfo setInfo{};
  setInfo.sType = VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO;
  setInfo.bindingCount = bindings;
  setInfo.pBindings = layoutBindings.data();
  VkDescriptorSetLayout setLayout = VK_NULL_HANDLE;
  check(vkCreateDescriptorSetLayout(device, &setInfo, nullptr, &setLayout), "vkCreateDescriptorSetLayout",
        name);
  p->setLayout = DescriptorSetLayoutHandle(device, setLayout);

  VkPushConstantRange range{};
  range.stageFlags = VK_SHADER_STAGE_COMPUTE_BIT;
  range.offset = 0;
  range.size = pushBytes;
  VkPipelineLayoutCreateInfo layoutInfo{};
  layoutInfo.sType = VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO;
  layoutInfo.setLayoutCount = 1;
  layoutInfo.pSetLayouts = &setLayout;
  layoutInfo.pushConstantRangeCount = pushBytes > 0 ? 1 : 0;
  layoutInfo.pPushConstantRanges = pushBytes > 0 ? &range : nullptr;
  VkPipelineLayout layout = VK_NULL_HANDLE;
  check(vkCreatePipelineLayout(device, &layoutInfo, nullptr, &layout), "vkCreatePipelineLayout", name);
  p->layout = PipelineLayoutHandle(device, layout);

  // constant_id 0 = local.x, 1 = local.y; an id the shader does not declare
  // (a 1-D shader without local_size_y_id) is ignored by Vulkan.
  const std::array<std::uint32_t, 2> specData{local[0], local[1]};
  const std::array<VkSpecializationMapEntry, 2> specEntries{
      VkSpecializationMapEntry{0, 0, sizeof(std::uint32_t)},
      VkSpecializationMapEntry{1, sizeof(std::uint32_t), sizeof(std::uint32_t)}};
  VkSpecializationInfo spec{};
  spec.mapEntryCount = static_cast<std::uint32_t>(specEntries.size());
  spec.pMapEntries = specEntries.data();
  spec.dataSize = sizeof specData;
  spec.pData = specData.data();

  VkComputePipelineCreateInfo pipelineInfo{};
  pipelineInfo.sType = VK_STRUCTURE_TYPE_COMPUTE_PIPELINE_CREATE_INFO;
  pipelineInfo.stage.sType = VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO;
  pipelineInfo.stage.stage = VK_SHADER_STAGE_COMPUTE_BIT;
  pipelineInfo.stage.module = shader.module.get();
  pipelineInfo.stage.pName = "main";
  pipelineInfo.stage.pSpecializationInfo = &spec;
  pipelineInfo.layout = layout;
  VkPipeline pipeline = VK_NULL_HANDLE;
  const VkResult result =
      vkCreateComputePipelines(device, VK_NULL_HANDLE, 1, &pipelineInfo, nullptr, &pipeline);
  if (result != VK_SUCCESS) {
    throw resultError(result, "vkCreateComputePipelines",
                      name + " local " + std::to_string(local[0]) + "x" + std::to_string(local[1]),
                      ErrorCode::CompileFailure);
  }
  p->pipeline = PipelineHandle(device, pipeline);
  return *pipelines_.emplace(key, std::move(p)).first->second;
}

const ComputePipeline& ProgramCache::pipeline(const std::string& program, const std::string& entry,
                                              std::array<std::uint32_t, 2> local, std::uint32_t bindings,
                                              std::uint32_t pushBytes) {
  std::lock_guard<std::mutex> lock(mutex_);
  return pipelineLocked(program, entry, local, bindings, pushBytes);
}

const ComputePipeline& ProgramCache::compile(const std::string& program, const std::string& entry,
                                             std::array<std::uint32_t, 2> local) {
  std::lock_guard<std::mutex> lock(mutex_);
  const ShaderInterface interface = shaderLocked(program, entry).interface;
  const std::uint32_t pushBytes = (interface.pushConstantBytes + 3U) & ~3U;  // ranges are multiples of 4
  return pipelineLocked(program, entry, local, interface.bindingCount, pushBytes);
}

}  // namespace strand::vulkan
