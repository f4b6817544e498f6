#include "opencl/opencl_buffer.hpp"

#include <memory>
#include <string>

#include "opencl/opencl_check.hpp"
#include "strand/error.hpp"

namespace strand::opencl {

Buffer createBuffer(cl_context context, DeviceMemoryBudget& budget, std::size_t bytes) {
  constexpr std::size_t kWord = 4;
  const std::size_t allocated = bytes == 0 ? kWord : (bytes + kWord - 1) / kWord * kWord;
  DeviceMemoryReservation held =
      budget.reserve(allocated, DeviceMemoryBudget::Use::Storage, "opencl: createBuffer");
  cl_int err = CL_SUCCESS;
  Mem mem = Mem::adopt(clCreateBuffer(context, CL_MEM_READ_WRITE, allocated, nullptr, &err));
  check(err, "clCreateBuffer", "(" + std::to_string(bytes) + " bytes)");
  auto impl = std::make_shared<ClBuffer>();
  impl->bytes = bytes;
  impl->mem = std::move(mem);
  impl->context = context;
  impl->allocatedBytes = allocated;
  impl->reservation = std::move(held);
  return Buffer(std::move(impl));
}

const ClBuffer& requireBuffer(const Buffer& buffer, cl_context context, const std::string& what) {
  if (!buffer) throw Error(ErrorCode::InvalidArgument, "opencl: " + what, "empty Buffer");
  const auto* cl = dynamic_cast<const ClBuffer*>(buffer.impl());
  if (cl == nullptr) {
    throw Error(ErrorCode::InvalidArgument, "opencl: " + what, "buffer was not created by an OpenCL backend");
  }
  if (cl->context != context) {
    throw Error(ErrorCode::InvalidArgument, "opencl: " + what,
                "buffer belongs to another OpenCL context (another Backend)");
  }
  return *cl;
}

}  // namespace strand::opencl
