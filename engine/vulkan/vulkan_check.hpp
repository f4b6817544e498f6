// VkResult checking: every Vulkan call that returns a VkResult goes through
// check(), which turns a failure into strand::Error(DeviceFailure) naming the
// call and the result, e.g.
//   "vulkan: vkCreateBuffer: VK_ERROR_OUT_OF_DEVICE_MEMORY (device memory is exhausted)".
#pragma once

#include <vulkan/vulkan.h>

#include <string>

#include "strand/error.hpp"

namespace strand::vulkan {

// "VK_ERROR_OUT_OF_DEVICE_MEMORY"; "VkResult(<n>)" for values this header does not know.
std::string resultName(VkResult result);
// resultName plus a short explanation, e.g. "VK_ERROR_INCOMPATIBLE_DRIVER (no Vulkan driver installed)".
std::string describeResult(VkResult result);

// The Error a failed call reports: context "vulkan: <call>", message
// describeResult(result) followed by detail when given.
Error resultError(VkResult result, const char* call, const std::string& detail = {},
                  ErrorCode code = ErrorCode::DeviceFailure);

// Throws resultError(result, call, detail) unless result is VK_SUCCESS.
// Positive non-error results (VK_INCOMPLETE, VK_NOT_READY, ...) are returned
// for the caller to handle only through the calls that expect them; here they
// count as failures too, so use check() only where VK_SUCCESS is the one
// acceptable outcome.
inline void check(VkResult result, const char* call, const std::string& detail = {}) {
  if (result != VK_SUCCESS) throw resultError(result, call, detail);
}

}  // namespace strand::vulkan
