// Just enough SPIR-V reflection to check a Dispatch against its shader: how
// many storage-buffer bindings set 0 uses and how many bytes of push
// constants the shader reads. compile() builds pipelines from these numbers.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

namespace strand::vulkan {

struct ShaderInterface {
  std::uint32_t bindingCount = 0;       // highest storage-buffer binding of set 0, plus one
  std::uint32_t pushConstantBytes = 0;  // end of the last push-constant member
};

// Throws Internal for a blob that is not SPIR-V, or for a shader that uses
// descriptors the backend does not bind (a set other than 0, uniform
// buffers, images, samplers). `name` is "program/entry", for messages.
ShaderInterface reflectSpirv(const unsigned char* data, std::size_t bytes, const std::string& name);

}  // namespace strand::vulkan
