// The C boundary: every entry point of strand.h runs its body through
// guarded(), which turns each exception into a strand_status and the
// thread-local last-error message, so that none crosses into C.
#pragma once

#include <exception>
#include <new>
#include <stdexcept>
#include <string>

#include "strand.h"
#include "strand/error.hpp"

namespace strand::capi {

// A failure the C boundary itself detects (null or stale handle), with its
// own status code.
class BoundaryError : public std::runtime_error {
 public:
  BoundaryError(strand_status status, const std::string& message)
      : std::runtime_error(message), status_(status) {}
  strand_status status() const noexcept { return status_; }

 private:
  strand_status status_;
};

strand_status statusOf(ErrorCode code) noexcept;
void clearLastError() noexcept;
// Records message as this thread's last error and returns status.
strand_status fail(strand_status status, const char* message) noexcept;

// Throws InvalidArgument naming the output parameter when it is null.
inline void requireOutput(const void* out, const char* name) {
  if (!out) throw BoundaryError(STRAND_ERROR_INVALID_ARGUMENT, std::string(name) + " is NULL");
}

template <typename F>
strand_status guarded(F&& body) noexcept {
  try {
    clearLastError();
    body();
    return STRAND_OK;
  } catch (const BoundaryError& e) {
    return fail(e.status(), e.what());
  } catch (const Error& e) {
    return fail(statusOf(e.code()), e.what());
  } catch (const std::bad_alloc&) {
    return fail(STRAND_ERROR_OUT_OF_MEMORY, "out of memory");
  } catch (const std::exception& e) {
    return fail(STRAND_ERROR_UNKNOWN, e.what());
  } catch (...) {
    return fail(STRAND_ERROR_UNKNOWN, "unknown exception");
  }
}

}  // namespace strand::capi
