#include "vulkan/vulkan_check.hpp"

namespace strand::vulkan {

namespace {

struct ResultText {
  const char* name;
  const char* meaning;
};

ResultText resultText(VkResult result) {
  switch (result) {
    case VK_SUCCESS:
      return {"VK_SUCCESS", "success"};
    case VK_NOT_READY:
      return {"VK_NOT_READY", "not ready yet"};
    case VK_TIMEOUT:
      return {"VK_TIMEOUT", "timed out"};
    case VK_EVENT_SET:
      return {"VK_EVENT_SET", "event signaled"};
    case VK_EVENT_RESET:
      return {"VK_EVENT_RESET", "event unsignaled"};
    case VK_INCOMPLETE:
      return {"VK_INCOMPLETE", "result array too small"};
    case VK_ERROR_OUT_OF_HOST_MEMORY:
      return {"VK_ERROR_OUT_OF_HOST_MEMORY", "host memory is exhausted"};
    case VK_ERROR_OUT_OF_DEVICE_MEMORY:
      return {"VK_ERROR_OUT_OF_DEVICE_MEMORY", "device memory is exhausted"};
    case VK_ERROR_INITIALIZATION_FAILED:
      return {"VK_ERROR_INITIALIZATION_FAILED", "driver initialization failed"};
    case VK_ERROR_DEVICE_LOST:
      return {"VK_ERROR_DEVICE_LOST", "the device was lost (driver crash or reset)"};
    case VK_ERROR_MEMORY_MAP_FAILED:
      return {"VK_ERROR_MEMORY_MAP_FAILED", "mapping device memory failed"};
    case VK_ERROR_LAYER_NOT_PRESENT:
      return {"VK_ERROR_LAYER_NOT_PRESENT", "a requested layer is not installed"};
    case VK_ERROR_EXTENSION_NOT_PRESENT:
      return {"VK_ERROR_EXTENSION_NOT_PRESENT", "a requested extension is not supported"};
    case VK_ERROR_FEATURE_NOT_PRESENT:
      return {"VK_ERROR_FEATURE_NOT_PRESENT", "a requested feature is not supported"};
    case VK_ERROR_INCOMPATIBLE_DRIVER:
      return {"VK_ERROR_INCOMPATIBLE_DRIVER",
              "no Vulkan driver installed, or none supports the requested version"};
    case VK_ERROR_TOO_MANY_OBJECTS:
      return {"VK_ERROR_TOO_MANY_OBJECTS", "too many objects of this type"};
    case VK_ERROR_FORMAT_NOT_SUPPORTED:
      return {"VK_ERROR_FORMAT_NOT_SUPPORTED", "format not supported"};
    case VK_ERROR_FRAGMENTED_POOL:
      return {"VK_ERROR_FRAGMENTED_POOL", "pool is fragmented"};
    case VK_ERROR_UNKNOWN:
      return {"VK_ERROR_UNKNOWN", "unknown driver error"};
    case VK_ERROR_OUT_OF_POOL_MEMORY:
      return {"VK_ERROR_OUT_OF_POOL_MEMORY", "descriptor pool is exhausted"};
    case VK_ERROR_INVALID_EXTERNAL_HANDLE:
      return {"VK_ERROR_INVALID_EXTERNAL_HANDLE", "invalid external handle"};
    case VK_ERROR_FRAGMENTATION:
      return {"VK_ERROR_FRAGMENTATION", "memory is fragmented"};
    case VK_ERROR_INVALID_OPAQUE_CAPTURE_ADDRESS:
      return {"VK_ERROR_INVALID_OPAQUE_CAPTURE_ADDRESS", "invalid opaque capture address"};
    case VK_PIPELINE_COMPILE_REQUIRED:
      return {"VK_PIPELINE_COMPILE_REQUIRED", "pipeline compile required"};
    case VK_ERROR_SURFACE_LOST_KHR:
      return {"VK_ERROR_SURFACE_LOST_KHR", "surface lost"};
    case VK_ERROR_NATIVE_WINDOW_IN_USE_KHR:
      return {"VK_ERROR_NATIVE_WINDOW_IN_USE_KHR", "native window in use"};
    case VK_SUBOPTIMAL_KHR:
      return {"VK_SUBOPTIMAL_KHR", "suboptimal"};
    case VK_ERROR_OUT_OF_DATE_KHR:
      return {"VK_ERROR_OUT_OF_DATE_KHR", "out of date"};
    case VK_ERROR_VALIDATION_FAILED_EXT:
      return {"VK_ERROR_VALIDATION_FAILED_EXT", "validation failed"};
    case VK_ERROR_INVALID_SHADER_NV:
      return {"VK_ERROR_INVALID_SHADER_NV", "invalid shader"};
    default:
      return {nullptr, nullptr};
  }
}

}  // namespace

std::string resultName(VkResult result) {
  const ResultText text = resultText(result);
  if (text.name) return text.name;
  return "VkResult(" + std::to_string(static_cast<int>(result)) + ")";
}

std::string describeResult(VkResult result) {
  const ResultText text = resultText(result);
  if (text.name) return std::string(text.name) + " (" + text.meaning + ")";
  return resultName(result);
}

Error resultError(VkResult result, const char* call, const std::string& detail, ErrorCode code) {
  std::string message = describeResult(result);
  if (!detail.empty()) message += ": " + detail;
  return Error(code, std::string("vulkan: ") + call, message);
}

}  // namespace strand::vulkan
