// RAII ownership of OpenCL objects. Handle<T> owns one reference to a cl_*
// object: it releases that reference when it goes away, copies retain a new
// one, and adopt() takes over a reference the caller already holds (what every
// clCreate* returns). No cl object of the backend is ever released by hand.
#pragma once

#include <CL/cl.h>

#include <utility>

namespace strand::opencl {

template <typename T>
struct HandleTraits;

#define STRAND_CL_HANDLE_TRAITS(type, retainFn, releaseFn)          \
  template <>                                                       \
  struct HandleTraits<type> {                                       \
    static cl_int retain(type h) noexcept { return retainFn(h); }   \
    static cl_int release(type h) noexcept { return releaseFn(h); } \
  };

STRAND_CL_HANDLE_TRAITS(cl_context, clRetainContext, clReleaseContext)
STRAND_CL_HANDLE_TRAITS(cl_command_queue, clRetainCommandQueue, clReleaseCommandQueue)
STRAND_CL_HANDLE_TRAITS(cl_mem, clRetainMemObject, clReleaseMemObject)
STRAND_CL_HANDLE_TRAITS(cl_program, clRetainProgram, clReleaseProgram)
STRAND_CL_HANDLE_TRAITS(cl_kernel, clRetainKernel, clReleaseKernel)
STRAND_CL_HANDLE_TRAITS(cl_event, clRetainEvent, clReleaseEvent)
STRAND_CL_HANDLE_TRAITS(cl_device_id, clRetainDevice, clReleaseDevice)

#undef STRAND_CL_HANDLE_TRAITS

template <typename T>
class Handle {
 public:
  Handle() = default;
  ~Handle() { reset(); }

  // Takes over one reference the caller holds (the result of a clCreate*).
  static Handle adopt(T raw) noexcept {
    Handle h;
    h.raw_ = raw;
    return h;
  }
  // Adds a reference of our own (clRetain*); the caller keeps its own.
  // Returns the clRetain* status; on failure the handle stays empty.
  static cl_int retain(T raw, Handle& out) noexcept {
    out.reset();
    if (raw == nullptr) return CL_SUCCESS;
    const cl_int err = HandleTraits<T>::retain(raw);
    if (err == CL_SUCCESS) out.raw_ = raw;
    return err;
  }

  Handle(const Handle& other) noexcept {
    if (other.raw_ != nullptr && HandleTraits<T>::retain(other.raw_) == CL_SUCCESS) raw_ = other.raw_;
  }
  Handle& operator=(const Handle& other) noexcept {
    if (this != &other) {
      Handle copy(other);
      swap(copy);
    }
    return *this;
  }
  Handle(Handle&& other) noexcept : raw_(std::exchange(other.raw_, nullptr)) {}
  Handle& operator=(Handle&& other) noexcept {
    if (this != &other) {
      reset();
      raw_ = std::exchange(other.raw_, nullptr);
    }
    return *this;
  }

  void reset() noexcept {
    if (raw_ != nullptr) {
      // A release can only fail for an invalid object, which would be a bug
      // here; there is nothing useful to do with that in a destructor.
      (void)HandleTraits<T>::release(raw_);
      raw_ = nullptr;
    }
  }
  void swap(Handle& other) noexcept { std::swap(raw_, other.raw_); }

  T get() const noexcept { return raw_; }
  // For clEnqueue*(..., &event): releases what is held, returns the slot.
  T* out() noexcept {
    reset();
    return &raw_;
  }
  explicit operator bool() const noexcept { return raw_ != nullptr; }

 private:
  T raw_ = nullptr;
};

using Context = Handle<cl_context>;
using Queue = Handle<cl_command_queue>;
using Mem = Handle<cl_mem>;
using Program = Handle<cl_program>;
using Kernel = Handle<cl_kernel>;
using Event = Handle<cl_event>;
using DeviceRef = Handle<cl_device_id>;

}  // namespace strand::opencl
