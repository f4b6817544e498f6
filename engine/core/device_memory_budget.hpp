// The one check of device allocations against what the device allows, and
// the engine's own count of the bytes it holds there. Every backend's
// allocation path (cpu buffers, Vulkan device and staging memory, OpenCL
// buffers) reserves through its budget before calling the driver, so a frame
// too large for the device is an InvalidArgument naming the size and the
// limit (exit 2 from the CLI), never an abort inside a driver. The soak
// benchmark and the tests read the counters (deviceMemoryBudget()).
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace strand {

class Backend;

struct DeviceMemoryLimit {
  enum class Scope {
    EachAllocation,     // any one allocation
    EachStorageBuffer,  // one buffer bound to a kernel (maxStorageBufferRange)
    AllLive,            // the sum of every live allocation (heap, global memory)
  };
  Scope scope = Scope::EachAllocation;
  std::uint64_t bytes = 0;
  std::string name;  // the device's own name for it, e.g. "CL_DEVICE_MAX_MEM_ALLOC_SIZE"
};

class DeviceMemoryBudget;

// Limits on memory that lives in this process's host memory (the cpu
// backend, and drivers that run on the CPU: lavapipe, PoCL): the physical
// memory, and, when an address-space limit (ulimit -v) is set, half of the
// address space it leaves free.
std::vector<DeviceMemoryLimit> hostMemoryLimits();

// Holds bytes of a budget until destroyed; kept by the buffer it stands for.
class DeviceMemoryReservation {
 public:
  DeviceMemoryReservation() = default;
  DeviceMemoryReservation(std::shared_ptr<DeviceMemoryBudget> budget, std::uint64_t bytes) noexcept
      : budget_(std::move(budget)), bytes_(bytes) {}
  ~DeviceMemoryReservation();
  DeviceMemoryReservation(DeviceMemoryReservation&& other) noexcept;
  DeviceMemoryReservation& operator=(DeviceMemoryReservation&& other) noexcept;
  DeviceMemoryReservation(const DeviceMemoryReservation&) = delete;
  DeviceMemoryReservation& operator=(const DeviceMemoryReservation&) = delete;

 private:
  void release() noexcept;
  std::shared_ptr<DeviceMemoryBudget> budget_;
  std::uint64_t bytes_ = 0;
};

class DeviceMemoryBudget : public std::enable_shared_from_this<DeviceMemoryBudget> {
 public:
  enum class Use { Storage, Staging };

  // `device` names the device in messages ("llvmpipe (LLVM 15.0.6, 256 bits)").
  static std::shared_ptr<DeviceMemoryBudget> create(std::string device,
                                                    std::vector<DeviceMemoryLimit> limits);

  // Throws InvalidArgument "<context>: N bytes (M MiB) exceed <name> of L bytes
  // on <device>" when bytes break a limit; otherwise counts them as live
  // until the reservation is destroyed. Thread-safe.
  DeviceMemoryReservation reserve(std::uint64_t bytes, Use use, const std::string& context);

  std::uint64_t liveBytes() const noexcept { return live_.load(); }
  std::uint64_t peakBytes() const noexcept { return peak_.load(); }
  std::uint64_t liveAllocations() const noexcept { return allocations_.load(); }
  const std::vector<DeviceMemoryLimit>& limits() const noexcept { return limits_; }

  DeviceMemoryBudget(std::string device, std::vector<DeviceMemoryLimit> limits);

 private:
  friend class DeviceMemoryReservation;
  void release(std::uint64_t bytes) noexcept;

  std::string device_;
  std::vector<DeviceMemoryLimit> limits_;
  std::atomic<std::uint64_t> live_{0};
  std::atomic<std::uint64_t> peak_{0};
  std::atomic<std::uint64_t> allocations_{0};
};

// Implemented by every backend of the engine; a backend from elsewhere (a
// test decorator) may not, and then has no budget.
class HasDeviceMemoryBudget {
 public:
  virtual const DeviceMemoryBudget& memoryBudget() const = 0;

 protected:
  ~HasDeviceMemoryBudget() = default;
};

// The budget of one of the engine's backends; nullptr for any other Backend.
const DeviceMemoryBudget* deviceMemoryBudget(const Backend& backend);

}  // namespace strand
