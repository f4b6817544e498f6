// The backend interface: one handle struct per device plus one
// compile/dispatch layer (the VkFFT split). Stages never see a VkDevice or a
// cl_context; they record Dispatch descriptions, which the Vulkan and OpenCL
// backends turn into SPIR-V pipelines or OpenCL kernels, and the CPU backend
// runs host tasks. Everything here is RAII: handles free their device memory
// when the last copy goes away.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace strand {

enum class BackendKind { Cpu, Vulkan, OpenCL };
enum class DeviceType { DiscreteGpu, IntegratedGpu, VirtualGpu, Cpu, Other };

const char* toString(BackendKind kind);
const char* toString(DeviceType type);
// Parses "cpu", "vulkan", "opencl"; throws InvalidArgument otherwise.
BackendKind parseBackendKind(const std::string& name);

// Facts about one device, as its driver reports them. Features are queried at
// run time, never assumed (lavapipe's subgroup size is its SIMD width, 4 or 8).
struct DeviceInfo {
  BackendKind backend = BackendKind::Cpu;
  int index = 0;       // position within its backend's enumeration
  std::string name;    // e.g. "llvmpipe (LLVM 15.0.6, 256 bits)"
  std::string driver;  // driver name and version
  std::string api;     // e.g. "Vulkan 1.3.238", "OpenCL 3.0 PoCL"
  DeviceType type = DeviceType::Other;
  std::uint32_t subgroupSize = 0;  // 0 when not reported
  bool fp16 = false;
  bool fp64 = false;
  bool floatAtomics = false;  // 32-bit float atomic add on global memory
  std::uint64_t globalMemoryBytes = 0;
  std::uint32_t maxWorkgroupInvocations = 0;
  std::uint32_t sharedMemoryBytes = 0;
  std::uint32_t computeUnits = 0;
};

// RAII handle on device memory. Copies share the allocation.
class Buffer {
 public:
  struct Impl {
    virtual ~Impl() = default;
    std::size_t bytes = 0;
  };
  Buffer() = default;
  explicit Buffer(std::shared_ptr<Impl> impl) : impl_(std::move(impl)) {}
  std::size_t bytes() const noexcept { return impl_ ? impl_->bytes : 0; }
  Impl* impl() const noexcept { return impl_.get(); }
  explicit operator bool() const noexcept { return static_cast<bool>(impl_); }
  // How many Buffer copies share the allocation (0 for an empty Buffer).
  long useCount() const noexcept { return impl_.use_count(); }

 private:
  std::shared_ptr<Impl> impl_;
};

// One 32-bit scalar argument: a push constant on Vulkan (packed in order, 4
// bytes each, as a std430 block of int/float members), a kernel argument on
// OpenCL (after the buffers, in order).
struct ScalarArg {
  enum class Type { Int, Float };
  Type type = Type::Int;
  std::uint32_t bits = 0;
  static ScalarArg i32(std::int32_t v);
  static ScalarArg f32(float v);
  std::int32_t asInt() const;
  float asFloat() const;
};

// One compute launch. `program` is the file stem shared by both GPU backends
// (shaders/<program>.comp compiled with -DENTRY_<ENTRY>, kernels/<program>.cl
// kernel <program>_<entry>); buffers bind in order (binding i / argument i).
struct Dispatch {
  std::string program;
  std::string entry;
  std::vector<Buffer> buffers;
  std::vector<ScalarArg> scalars;
  std::array<std::uint32_t, 2> global{1, 1};   // work items; rounded up to local
  std::array<std::uint32_t, 2> local{16, 16};  // spec constants 0,1 / -DLOCAL_X,-DLOCAL_Y
};

struct Timing {
  std::string label;
  double ms = 0.0;
};

// A recorded batch of work for one frame. Record, submit(), then wait() (or
// poll ready()); after wait() the downloads are filled and timings() holds the
// device time of each timer scope. reset() makes the list recordable again.
class CommandList {
 public:
  virtual ~CommandList() = default;
  // Copies src now, so the caller may reuse it at once; runs in order.
  virtual void upload(const Buffer& dst, const void* src, std::size_t bytes) = 0;
  // Sets every 32-bit word of dst to value.
  virtual void fill(const Buffer& dst, std::uint32_t value) = 0;
  // GPU backends only.
  virtual void dispatch(const Dispatch& d) = 0;
  // CPU backend only: runs task in order with the other commands.
  virtual void hostTask(std::function<void()> task) = 0;
  // Makes all earlier writes visible to later commands.
  virtual void barrier() = 0;
  // Reads src back after the earlier commands; dst must outlive wait().
  virtual void download(const Buffer& src, void* dst, std::size_t bytes) = 0;
  // Device-timed scope (timestamp queries, profiling events, steady clock).
  virtual void beginTimer(const std::string& label) = 0;
  virtual void endTimer() = 0;
  virtual void submit() = 0;
  virtual bool ready() = 0;
  virtual void wait() = 0;
  virtual std::vector<Timing> timings() const = 0;
  virtual void reset() = 0;
};

class Backend {
 public:
  virtual ~Backend() = default;
  virtual const DeviceInfo& info() const = 0;
  BackendKind kind() const { return info().backend; }
  virtual Buffer createBuffer(std::size_t bytes) = 0;
  virtual std::unique_ptr<CommandList> createCommandList() = 0;
  // Builds (and caches) one program entry for a local size, so build errors
  // surface before a frame is recorded. No-op on the CPU backend.
  virtual void compile(const std::string& program, const std::string& entry,
                       std::array<std::uint32_t, 2> local) = 0;
  // Names of every embedded program entry, "program/entry" (empty on CPU).
  virtual std::vector<std::string> programEntries() const = 0;
  // Whether command lists of this backend can use `buffer` (made by it, or
  // wrapped from its native device); false for another backend's buffer.
  virtual bool owns(const Buffer& buffer) const = 0;
};

}  // namespace strand
