// Shader modules and compute pipelines built from the embedded SPIR-V,
// compiled once and cached (thread-safe). A pipeline is keyed by program,
// entry and local size, plus the buffer and push-constant counts its layout
// was made for: set 0 holds `bindings` storage buffers at bindings
// 0..bindings-1, and one compute-stage push-constant range holds the scalars
// (4 bytes each, in order). Specialization constants 0 and 1 are local.x and
// local.y (`layout(local_size_x_id = 0, local_size_y_id = 1) in;`).
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <tuple>

#include "vulkan/vulkan_device.hpp"
#include "vulkan/vulkan_handles.hpp"
#include "vulkan/vulkan_spirv_reflect.hpp"

namespace strand::vulkan {

struct ComputePipeline {
  DescriptorSetLayoutHandle setLayout;
  PipelineLayoutHandle layout;
  PipelineHandle pipeline;
  std::uint32_t bindingCount = 0;
  std::uint32_t pushConstantBytes = 0;
};

class ProgramCache {
 public:
  explicit ProgramCache(std::shared_ptr<DeviceContext> context);
  ProgramCache(const ProgramCache&) = delete;
  ProgramCache& operator=(const ProgramCache&) = delete;

  // The pipeline for a dispatch binding `bindings` buffers with `pushBytes`
  // of scalars. Throws InvalidArgument for a local size or push-constant size
  // over the device limits, or counts below what the shader uses; Internal
  // for a program that is not embedded; CompileFailure when the driver
  // rejects the pipeline. The reference stays valid while the cache lives.
  const ComputePipeline& pipeline(const std::string& program, const std::string& entry,
                                  std::array<std::uint32_t, 2> local, std::uint32_t bindings,
                                  std::uint32_t pushBytes);
  // The pipeline with the shader's own binding and push-constant counts (the
  // one a matching dispatch reuses), for Backend::compile().
  const ComputePipeline& compile(const std::string& program, const std::string& entry,
                                 std::array<std::uint32_t, 2> local);

 private:
  struct Shader {
    ShaderModuleHandle module;
    ShaderInterface interface;
  };
  using Key =
      std::tuple<std::string, std::string, std::uint32_t, std::uint32_t, std::uint32_t, std::uint32_t>;

  const Shader& shaderLocked(const std::string& program, const std::string& entry);
  const ComputePipeline& pipelineLocked(const std::string& program, const std::string& entry,
                                        std::array<std::uint32_t, 2> local, std::uint32_t bindings,
                                        std::uint32_t pushBytes);

  std::shared_ptr<DeviceContext> context_;  // declared first: destroyed last
  std::mutex mutex_;
  std::map<std::string, std::unique_ptr<Shader>> shaders_;  // "program/entry"
  std::map<Key, std::unique_ptr<ComputePipeline>> pipelines_;
};

}  // namespace strand::vulkan
