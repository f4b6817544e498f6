// Which handles of one type are alive. The C caller owns each handle; the
// registry only remembers the live addresses, so that a destroyed (or never
// created) handle is reported as STRAND_ERROR_INVALID_HANDLE before it is
// dereferenced. An address reused by a later handle of the same type cannot
// be told apart from the original (strand.h says so).
#pragma once

#include <memory>
#include <mutex>
#include <string>
#include <unordered_set>

#include "boundary.hpp"

namespace strand::capi {

template <typename T>
class HandleRegistry {
 public:
  explicit HandleRegistry(const char* typeName) : typeName_(typeName) {}

  // Registers a new handle and hands its ownership to the C caller.
  T* adopt(std::unique_ptr<T> handle) {
    std::lock_guard lock(mutex_);
    live_.insert(handle.get());
    return handle.release();
  }

  // The live handle h, or a NULL_HANDLE / INVALID_HANDLE error.
  T& get(const T* h) const {
    if (!h) throw BoundaryError(STRAND_ERROR_NULL_HANDLE, std::string(typeName_) + " handle is NULL");
    std::lock_guard lock(mutex_);
    if (!live_.count(h)) throw invalid();
    return *const_cast<T*>(h);
  }

  // Takes ownership back from the C caller: h is no longer live.
  std::unique_ptr<T> release(T* h) {
    if (!h) throw BoundaryError(STRAND_ERROR_NULL_HANDLE, std::string(typeName_) + " handle is NULL");
    std::lock_guard lock(mutex_);
    if (live_.erase(h) == 0) throw invalid();
    return std::unique_ptr<T>(h);
  }

 private:
  BoundaryError invalid() const {
    return BoundaryError(STRAND_ERROR_INVALID_HANDLE, std::string(typeName_) +
                                                          " handle is not live (destroyed, handed to a "
                                                          "pipeline, or never created)");
  }

  const char* typeName_;
  mutable std::mutex mutex_;
  std::unordered_set<const T*> live_;
};

}  // namespace strand::capi
