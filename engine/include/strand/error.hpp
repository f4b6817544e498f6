// The one exception type of the engine. Every failure carries the operation
// and the context (stage, backend, parameter) that produced it, so a user sees
// what went wrong without a debugger.
#pragma once

#include <stdexcept>
#include <string>

namespace strand {

enum class ErrorCode {
  InvalidArgument,     // bad parameter value or combination
  InvalidImage,        // empty, wrong type, non-finite, mismatched sizes
  BackendUnavailable,  // backend or device not present
  DeviceFailure,       // a driver call failed
  CompileFailure,      // shader or kernel did not build
  Io,                  // unreadable input, unwritable output, corrupt file
  Internal,            // a bug: an invariant of the engine did not hold
};

const char* toString(ErrorCode code);

class Error : public std::runtime_error {
 public:
  Error(ErrorCode code, std::string context, const std::string& message);

  ErrorCode code() const noexcept { return code_; }
  const std::string& context() const noexcept { return context_; }

 private:
  ErrorCode code_;
  std::string context_;
};

// Throws Error(code, context, message) when cond is false.
inline void require(bool cond, ErrorCode code, const std::string& context, const std::string& message) {
  if (!cond) throw Error(code, context, message);
}

}  // namespace strand
