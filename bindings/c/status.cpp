// Status codes and the per-thread last-error message.
#include <cstring>
#include <string>
#include <type_traits>

#include "boundary.hpp"

namespace strand::capi {
namespace {
thread_local std::string lastError;
}

strand_status statusOf(ErrorCode code) noexcept {
  switch (code) {
    case ErrorCode::InvalidArgument:
      return STRAND_ERROR_INVALID_ARGUMENT;
    case ErrorCode::InvalidImage:
      return STRAND_ERROR_INVALID_IMAGE;
    case ErrorCode::BackendUnavailable:
      return STRAND_ERROR_BACKEND_UNAVAILABLE;
    case ErrorCode::DeviceFailure:
      return STRAND_ERROR_DEVICE_FAILURE;
    case ErrorCode::CompileFailure:
      return STRAND_ERROR_COMPILE_FAILURE;
    case ErrorCode::Io:
      return STRAND_ERROR_IO;
    case ErrorCode::Internal:
      return STRAND_ERROR_INTERNAL;
  }
  return STRAND_ERROR_UNKNOWN;
}

void clearLastError() noexcept {
  lastError.clear();
}

strand_status fail(strand_status status, const char* message) noexcept {
  try {
    lastError = message;
  } catch (...) {
    // No memory for the message: keep the status, lose the text.
    lastError.clear();
  }
  return status;
}

}  // namespace strand::capi

extern "C" {

const char* strand_status_string(strand_status status) {
  // A C caller may pass any int. Loading an enum outside its enumerators'
  // range is undefined in C++ (UBSan, make sanitize), so read it as its
  // underlying integer.
  std::underlying_type_t<strand_status> code;
  std::memcpy(&code, &status, sizeof code);
  switch (code) {
    case STRAND_OK:
      return "ok";
    case STRAND_ERROR_INVALID_ARGUMENT:
      return "invalid argument";
    case STRAND_ERROR_INVALID_IMAGE:
      return "invalid image";
    case STRAND_ERROR_BACKEND_UNAVAILABLE:
      return "backend unavailable";
    case STRAND_ERROR_DEVICE_FAILURE:
      return "device failure";
    case STRAND_ERROR_COMPILE_FAILURE:
      return "compile failure";
    case STRAND_ERROR_IO:
      return "i/o error";
    case STRAND_ERROR_INTERNAL:
      return "internal error";
    case STRAND_ERROR_NULL_HANDLE:
      return "null handle";
    case STRAND_ERROR_INVALID_HANDLE:
      return "invalid handle";
    case STRAND_ERROR_OUT_OF_MEMORY:
      return "out of memory";
    case STRAND_ERROR_UNKNOWN:
      return "unknown error";
  }
  return "unknown status";
}

const char* strand_last_error(void) {
  return strand::capi::lastError.c_str();
}

}  // extern "C"
