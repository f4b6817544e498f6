#include "cpu/cpu_backend.hpp"

#include <chrono>
#include <cstring>
#include <future>
#include <new>
#include <thread>

#include "core/device_memory_budget.hpp"
#include "strand/error.hpp"

namespace strand::cpu {
namespace {

struct CpuBuffer final : Buffer::Impl {
  CpuBuffer(std::size_t n, DeviceMemoryReservation held)
      : reservation(std::move(held)), words((n + 3) / 4, 0u) {
    bytes = n;
  }
  DeviceMemoryReservation reservation;
  std::vector<std::uint32_t> words;  // 4-byte aligned storage for floats
};

CpuBuffer& cpuBuffer(const Buffer& b) {
  auto* impl = dynamic_cast<CpuBuffer*>(b.impl());
  if (!impl) throw Error(ErrorCode::Internal, "cpu", "buffer does not belong to the cpu backend");
  return *impl;
}

// Records closures and runs them on a worker thread at submit(), so a frame
// computes while the caller works on the previous one.
class CpuCommandList final : public CommandList {
 public:
  void upload(const Buffer& dst, const void* src, std::size_t bytes) override {
    checkRecording();
    auto& b = cpuBuffer(dst);
    require(bytes <= b.bytes, ErrorCode::InvalidArgument, "cpu upload", "more bytes than the buffer holds");
    auto copy = std::make_shared<std::vector<unsigned char>>(static_cast<const unsigned char*>(src),
                                                             static_cast<const unsigned char*>(src) + bytes);
    Buffer keep = dst;
    tasks_.push_back([keep, copy] { std::memcpy(cpuBuffer(keep).words.data(), copy->data(), copy->size()); });
  }
  void fill(const Buffer& dst, std::uint32_t value) override {
    checkRecording();
    Buffer keep = dst;
    tasks_.push_back([keep, value] {
      auto& w = cpuBuffer(keep).words;
      std::fill(w.begin(), w.end(), value);
    });
  }
  void dispatch(const Dispatch& d) override {
    throw Error(
        ErrorCode::Internal, "cpu",
        "dispatch of " + d.program + "/" + d.entry + " on the cpu backend (stages use host tasks there)");
  }
  void hostTask(std::function<void()> task) override {
    checkRecording();
    tasks_.push_back(std::move(task));
  }
  void barrier() override {}  // tasks run in order
  void download(const Buffer& src, void* dst, std::size_t bytes) override {
    checkRecording();
    require(bytes <= src.bytes(), ErrorCode::InvalidArgument, "cpu download",
            "more bytes than the buffer holds");
    Buffer keep = src;
    tasks_.push_back([keep, dst, bytes] { std::memcpy(dst, cpuBuffer(keep).words.data(), bytes); });
  }
  void beginTimer(const std::string& label) override {
    checkRecording();
    const std::size_t slot = timings_.size();
    timings_.push_back({label, 0.0});
    tasks_.push_back([this, slot] { starts_[slot] = Clock::now(); });
    open_.push_back(slot);
    starts_.resize(timings_.size());
  }
  void endTimer() override {
    checkRecording();
    require(!open_.empty(), ErrorCode::Internal, "cpu", "endTimer without beginTimer");
    const std::size_t slot = open_.back();
    open_.pop_back();
    tasks_.push_back([this, slot] {
      timings_[slot].ms = std::chrono::duration<double, std::milli>(Clock::now() - starts_[slot]).count();
    });
  }
  void submit() override {
    checkRecording();
    submitted_ = true;
    future_ = std::async(std::launch::async, [this] {
      for (auto& t : tasks_) t();
    });
  }
  bool ready() override {
    return submitted_ && future_.valid() &&
           future_.wait_for(std::chrono::seconds(0)) == std::future_status::ready;
  }
  void wait() override {
    require(submitted_, ErrorCode::Internal, "cpu", "wait() before submit()");
    if (future_.valid()) future_.get();  // rethrows a task's exception
  }
  std::vector<Timing> timings() const override { return timings_; }
  void reset() override {
    if (future_.valid()) future_.wait();
    tasks_.clear();
    timings_.clear();
    starts_.clear();
    open_.clear();
    submitted_ = false;
  }
  ~CpuCommandList() override {
    if (future_.valid()) future_.wait();
  }

 private:
  using Clock = std::chrono::steady_clock;
  void checkRecording() const {
    require(!submitted_, ErrorCode::Internal, "cpu",
            "recording into a submitted command list (reset() first)");
  }
  std::vector<std::function<void()>> tasks_;
  std::vector<Timing> timings_;
  std::vector<Clock::time_point> starts_;
  std::vector<std::size_t> open_;
  std::future<void> future_;
  bool submitted_ = false;
};

// Its sane cap: all buffers together within the host's physical memory and
// the process's address-space limit.
class CpuBackend final : public Backend, public HasDeviceMemoryBudget {
 public:
  CpuBackend() : info_(deviceInfo()), budget_(DeviceMemoryBudget::create(info_.name, hostMemoryLimits())) {}
  const DeviceInfo& info() const override { return info_; }
  Buffer createBuffer(std::size_t bytes) override {
    require(bytes > 0, ErrorCode::InvalidArgument, "cpu", "buffer size must be positive");
    DeviceMemoryReservation held =
        budget_->reserve(bytes, DeviceMemoryBudget::Use::Storage, "cpu: createBuffer");
    try {
      return Buffer(std::make_shared<CpuBuffer>(bytes, std::move(held)));
    } catch (const std::bad_alloc&) {
      // A process memory limit (ulimit -v, a cgroup) below the physical memory.
      throw Error(
          ErrorCode::InvalidArgument, "cpu: createBuffer",
          "a buffer of " + std::to_string(bytes) +
              " bytes could not be allocated in host memory; the frame is too large for this process");
    }
  }
  const DeviceMemoryBudget& memoryBudget() const override { return *budget_; }
  std::unique_ptr<CommandList> createCommandList() override { return std::make_unique<CpuCommandList>(); }
  void compile(const std::string&, const std::string&, std::array<std::uint32_t, 2>) override {}
  std::vector<std::string> programEntries() const override { return {}; }
  // Host memory is one address space: every cpu backend can use every cpu buffer.
  bool owns(const Buffer& buffer) const override {
    return dynamic_cast<CpuBuffer*>(buffer.impl()) != nullptr;
  }

 private:
  DeviceInfo info_;
  std::shared_ptr<DeviceMemoryBudget> budget_;
};

}  // namespace

DeviceInfo deviceInfo() {
  DeviceInfo d;
  d.backend = BackendKind::Cpu;
  d.index = 0;
  d.name = "host cpu (" + std::to_string(std::max(1u, std::thread::hardware_concurrency())) + " threads)";
  d.driver = "strand cpu backend";
  d.api = "C++20";
  d.type = DeviceType::Cpu;
  d.fp16 = false;
  d.fp64 = true;
  d.floatAtomics = true;
  d.computeUnits = std::max(1u, std::thread::hardware_concurrency());
  return d;
}

std::unique_ptr<Backend> create() {
  return std::make_unique<CpuBackend>();
}

float* hostData(const Buffer& buffer) {
  return reinterpret_cast<float*>(cpuBuffer(buffer).words.data());
}

}  // namespace strand::cpu
