#include "vulkan/vulkan_spirv_reflect.hpp"

#include <algorithm>
#include <cstring>
#include <functional>
#include <unordered_map>
#include <unordered_set>
#include <vector>

#include "strand/error.hpp"

namespace strand::vulkan {

namespace {

// Opcodes, decorations and storage classes from the SPIR-V specification.
enum : std::uint32_t {
  OpTypeBool = 20,
  OpTypeInt = 21,
  OpTypeFloat = 22,
  OpTypeVector = 23,
  OpTypeMatrix = 24,
  OpTypeArray = 28,
  OpTypeStruct = 30,
  OpTypePointer = 32,
  OpConstant = 43,
  OpVariable = 59,
  OpDecorate = 71,
  OpMemberDecorate = 72,
};
enum : std::uint32_t {
  DecorationBufferBlock = 3,
  DecorationArrayStride = 6,
  DecorationBinding = 33,
  DecorationDescriptorSet = 34,
  DecorationOffset = 35,
};
enum : std::uint32_t {
  StorageUniformConstant = 0,
  StorageUniform = 2,
  StoragePushConstant = 9,
  StorageStorageBuffer = 12,
};
constexpr std::uint32_t kMagic = 0x07230203;

struct Type {
  std::uint32_t opcode = 0;
  std::vector<std::uint32_t> operands;  // words after the result id
};

}  // namespace

ShaderInterface reflectSpirv(const unsigned char* data, std::size_t bytes, const std::string& name) {
  const std::string context = "vulkan: SPIR-V " + name;
  require(bytes >= 20 && bytes % 4 == 0, ErrorCode::Internal, context, "blob is not SPIR-V (size)");
  std::vector<std::uint32_t> words(bytes / 4);
  std::memcpy(words.data(), data, bytes);
  require(words[0] == kMagic, ErrorCode::Internal, context, "blob is not SPIR-V (magic number)");

  std::unordered_map<std::uint32_t, Type> types;
  std::unordered_map<std::uint32_t, std::uint32_t> constants;  // id -> 32-bit value
  std::unordered_map<std::uint32_t, std::uint32_t> binding, set, arrayStride;
  std::unordered_set<std::uint32_t> bufferBlocks;                 // SPIR-V 1.0-1.2 storage buffers
  std::unordered_map<std::uint64_t, std::uint32_t> memberOffset;  // (struct << 32 | member) -> offset
  struct Variable {
    std::uint32_t id, pointerType, storage;
  };
  std::vector<Variable> variables;

  for (std::size_t i = 5; i < words.size();) {
    const std::uint32_t count = words[i] >> 16;
    const std::uint32_t opcode = words[i] & 0xffffU;
    require(count > 0 && i + count <= words.size(), ErrorCode::Internal, context, "truncated instruction");
    const std::uint32_t* w = &words[i];
    switch (opcode) {
      case OpTypeBool:
      case OpTypeInt:
      case OpTypeFloat:
      case OpTypeVector:
      case OpTypeMatrix:
      case OpTypeArray:
      case OpTypeStruct:
      case OpTypePointer:
        if (count >= 2) types[w[1]] = Type{opcode, std::vector<std::uint32_t>(w + 2, w + count)};
        break;
      case OpConstant:
        if (count >= 4) constants[w[2]] = w[3];
        break;
      case OpVariable:
        if (count >= 4) variables.push_back({w[2], w[1], w[3]});
        break;
      case OpDecorate:
        if (count >= 3) {
          if (w[2] == DecorationBinding && count >= 4) binding[w[1]] = w[3];
          if (w[2] == DecorationDescriptorSet && count >= 4) set[w[1]] = w[3];
          if (w[2] == DecorationArrayStride && count >= 4) arrayStride[w[1]] = w[3];
          if (w[2] == DecorationBufferBlock) bufferBlocks.insert(w[1]);
        }
        break;
      case OpMemberDecorate:
        if (count >= 5 && w[3] == DecorationOffset) {
          memberOffset[(std::uint64_t{w[1]} << 32) | w[2]] = w[4];
        }
        break;
      default:
        break;
    }
    i += count;
  }

  // Byte size of a push-constant member type (scalars, vectors, matrices,
  // sized arrays, nested structs).
  std::function<std::uint32_t(std::uint32_t)> sizeOf = [&](std::uint32_t id) -> std::uint32_t {
    const auto it = types.find(id);
    if (it == types.end()) return 4;
    const Type& t = it->second;
    switch (t.opcode) {
      case OpTypeBool:
        return 4;
      case OpTypeInt:
      case OpTypeFloat:
        return t.operands.empty() ? 4 : t.operands[0] / 8;
      case OpTypeVector:
      case OpTypeMatrix:
        return t.operands.size() < 2 ? 4 : sizeOf(t.operands[0]) * t.operands[1];
      case OpTypeArray: {
        if (t.operands.size() < 2) return 4;
        const auto length = constants.find(t.operands[1]);
        const auto stride = arrayStride.find(id);
        const std::uint32_t n = length == constants.end() ? 1 : length->second;
        const std::uint32_t element = stride == arrayStride.end() ? sizeOf(t.operands[0]) : stride->second;
        return n * element;
      }
      case OpTypeStruct: {
        std::uint32_t end = 0;
        for (std::uint32_t m = 0; m < t.operands.size(); ++m) {
          const auto offset = memberOffset.find((std::uint64_t{id} << 32) | m);
          const std::uint32_t start = offset == memberOffset.end() ? end : offset->second;
          end = std::max(end, start + sizeOf(t.operands[m]));
        }
        return end;
      }
      default:
        return 4;
    }
  };
  auto pointee = [&](std::uint32_t pointerType) -> std::uint32_t {
    const auto it = types.find(pointerType);
    if (it == types.end() || it->second.opcode != OpTypePointer || it->second.operands.size() < 2) return 0;
    return it->second.operands[1];
  };

  ShaderInterface result;
  for (const Variable& v : variables) {
    if (v.storage == StoragePushConstant) {
      result.pushConstantBytes = std::max(result.pushConstantBytes, sizeOf(pointee(v.pointerType)));
      continue;
    }
    if (v.storage != StorageUniform && v.storage != StorageStorageBuffer &&
        v.storage != StorageUniformConstant) {
      continue;
    }
    if (binding.find(v.id) == binding.end()) continue;
    const std::uint32_t s = set.count(v.id) != 0 ? set[v.id] : 0;
    require(s == 0, ErrorCode::Internal, context,
            "uses descriptor set " + std::to_string(s) + "; the backend binds set 0 only");
    const std::uint32_t block = pointee(v.pointerType);
    const bool storageBuffer =
        v.storage == StorageStorageBuffer || (v.storage == StorageUniform && bufferBlocks.count(block) != 0);
    require(storageBuffer, ErrorCode::Internal, context,
            "binding " + std::to_string(binding[v.id]) +
                " is not a storage buffer; the backend binds storage buffers only");
    result.bindingCount = std::max(result.bindingCount, binding[v.id] + 1);
  }
  return result;
}

}  // namespace strand::vulkan
