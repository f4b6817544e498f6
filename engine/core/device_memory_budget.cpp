#include "core/device_memory_budget.hpp"

#include <sys/resource.h>
#include <unistd.h>

#include <fstream>
#include <utility>

#include "strand/backend.hpp"
#include "strand/error.hpp"

namespace strand {
namespace {

std::string mebibytes(std::uint64_t bytes) {
  const std::uint64_t tenths = (bytes * 10 + (1u << 19)) >> 20;
  return std::to_string(tenths / 10) + "." + std::to_string(tenths % 10) + " MiB";
}

bool applies(DeviceMemoryLimit::Scope scope, DeviceMemoryBudget::Use use) {
  return scope != DeviceMemoryLimit::Scope::EachStorageBuffer || use == DeviceMemoryBudget::Use::Storage;
}

}  // namespace

std::vector<DeviceMemoryLimit> hostMemoryLimits() {
  std::vector<DeviceMemoryLimit> limits;
  const long pages = sysconf(_SC_PHYS_PAGES);
  const long pageBytes = sysconf(_SC_PAGESIZE);
  if (pages > 0 && pageBytes > 0) {
    limits.push_back({DeviceMemoryLimit::Scope::AllLive,
                      static_cast<std::uint64_t>(pages) * static_cast<std::uint64_t>(pageBytes),
                      "the host's physical memory"});
  }
  // Under an address-space limit, device buffers get half of what is left
  // when the backend is made; the rest is for the host's copies of the same
  // frames (input, readback). PoCL asserts (pocl_create_migration_commands)
  // and aborts when its malloc fails, so its buffers must never reach it.
  rlimit addressSpace{};
  if (getrlimit(RLIMIT_AS, &addressSpace) == 0 && addressSpace.rlim_cur != RLIM_INFINITY) {
    const std::uint64_t cap = addressSpace.rlim_cur;
    std::uint64_t usedPages = 0;
    std::ifstream("/proc/self/statm") >> usedPages;
    const std::uint64_t used = usedPages * static_cast<std::uint64_t>(pageBytes > 0 ? pageBytes : 4096);
    limits.push_back({DeviceMemoryLimit::Scope::AllLive, used < cap ? (cap - used) / 2 : 1,
                      "half the address space left under this process's limit (ulimit -v)"});
  }
  return limits;
}

DeviceMemoryReservation::~DeviceMemoryReservation() {
  release();
}

DeviceMemoryReservation::DeviceMemoryReservation(DeviceMemoryReservation&& other) noexcept
    : budget_(std::move(other.budget_)), bytes_(std::exchange(other.bytes_, 0)) {}

DeviceMemoryReservation& DeviceMemoryReservation::operator=(DeviceMemoryReservation&& other) noexcept {
  if (this != &other) {
    release();
    budget_ = std::move(other.budget_);
    bytes_ = std::exchange(other.bytes_, 0);
  }
  return *this;
}

void DeviceMemoryReservation::release() noexcept {
  if (budget_) budget_->release(bytes_);
  budget_.reset();
  bytes_ = 0;
}

DeviceMemoryBudget::DeviceMemoryBudget(std::string device, std::vector<DeviceMemoryLimit> limits)
    : device_(std::move(device)), limits_(std::move(limits)) {}

std::shared_ptr<DeviceMemoryBudget> DeviceMemoryBudget::create(std::string device,
                                                               std::vector<DeviceMemoryLimit> limits) {
  return std::make_shared<DeviceMemoryBudget>(std::move(device), std::move(limits));
}

DeviceMemoryReservation DeviceMemoryBudget::reserve(std::uint64_t bytes, Use use,
                                                    const std::string& context) {
  const auto refuse = [&](const DeviceMemoryLimit& limit, const std::string& what) {
    throw Error(ErrorCode::InvalidArgument, context,
                what + " of " + std::to_string(bytes) + " bytes (" + mebibytes(bytes) + ") exceeds " +
                    limit.name + " of " + std::to_string(limit.bytes) + " bytes (" + mebibytes(limit.bytes) +
                    ") on " + device_ + "; the frame is too large for this device");
  };
  for (const DeviceMemoryLimit& limit : limits_) {
    if (limit.bytes == 0 || !applies(limit.scope, use) || limit.scope == DeviceMemoryLimit::Scope::AllLive)
      continue;
    if (bytes > limit.bytes) refuse(limit, use == Use::Storage ? "a buffer" : "a staging buffer");
  }
  // Reserve first, then check the total, so concurrent reservations cannot
  // both pass a limit that only one of them fits under.
  const std::uint64_t total = live_.fetch_add(bytes) + bytes;
  for (const DeviceMemoryLimit& limit : limits_) {
    if (limit.scope != DeviceMemoryLimit::Scope::AllLive || limit.bytes == 0 || total <= limit.bytes)
      continue;
    live_.fetch_sub(bytes);
    refuse(limit, "with " + std::to_string(total - bytes) + " bytes already allocated, a buffer");
  }
  allocations_.fetch_add(1);
  std::uint64_t peak = peak_.load();
  while (total > peak && !peak_.compare_exchange_weak(peak, total)) {
  }
  return DeviceMemoryReservation(shared_from_this(), bytes);
}

void DeviceMemoryBudget::release(std::uint64_t bytes) noexcept {
  live_.fetch_sub(bytes);
  allocations_.fetch_sub(1);
}

const DeviceMemoryBudget* deviceMemoryBudget(const Backend& backend) {
  const auto* owner = dynamic_cast<const HasDeviceMemoryBudget*>(&backend);
  return owner != nullptr ? &owner->memoryBudget() : nullptr;
}

}  // namespace strand
