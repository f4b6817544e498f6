#include "strand/error.hpp"

namespace strand {

const char* toString(ErrorCode code) {
  switch (code) {
    case ErrorCode::InvalidArgument:
      return "invalid argument";
    case ErrorCode::InvalidImage:
      return "invalid image";
    case ErrorCode::BackendUnavailable:
      return "backend unavailable";
    case ErrorCode::DeviceFailure:
      return "device failure";
    case ErrorCode::CompileFailure:
      return "compile failure";
    case ErrorCode::Io:
      return "i/o error";
    case ErrorCode::Internal:
      return "internal error";
  }
  return "error";
}

Error::Error(ErrorCode code, std::string context, const std::string& message)
    : std::runtime_error(context.empty() ? message : context + ": " + message),
      code_(code),
      context_(std::move(context)) {}

}  // namespace strand
