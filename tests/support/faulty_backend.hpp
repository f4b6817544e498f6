// A Backend decorator for the fault-injection tests: it forwards everything
// to a real backend and, when armed, fails the way drivers fail. Test code
// only; the engine knows nothing of it.
//   DeviceLost:      a frame is submitted, then wait() reports the device
//                    lost (VK_ERROR_DEVICE_LOST); the device stays lost, so
//                    every later submit and wait on this backend fails too.
//   ProgramBuild:    recording a stage's program fails to build (the GPU
//                    backends build at the first dispatch; on cpu, the first
//                    host task stands for it). Fires once.
//   Allocation:     createBuffer() fails (VK_ERROR_OUT_OF_DEVICE_MEMORY). Fires once.
//   ReadbackTimeout: wait() gives up on a frame (the work is left to finish,
//                    as a real timeout leaves it). Fires once.
// `after` skips that many opportunities (submits, dispatches, allocations,
// waits) before the fault fires.
#pragma once

#include <atomic>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "strand/backend.hpp"
#include "strand/error.hpp"

namespace strand::test {

enum class Fault { None, DeviceLost, ProgramBuild, Allocation, ReadbackTimeout };

inline const char* toString(Fault f) {
  switch (f) {
    case Fault::None:
      return "none";
    case Fault::DeviceLost:
      return "device lost mid-frame";
    case Fault::ProgramBuild:
      return "program build failure";
    case Fault::Allocation:
      return "allocation failure";
    case Fault::ReadbackTimeout:
      return "readback timeout";
  }
  return "?";
}

class FaultyBackend final : public Backend {
 public:
  explicit FaultyBackend(std::unique_ptr<Backend> inner) : inner_(std::move(inner)) {}

  void arm(Fault fault, int after = 0) {
    fault_ = fault;
    countdown_ = after;
  }
  int fired() const { return fired_; }
  bool lost() const { return lost_; }
  Backend& inner() { return *inner_; }

  const DeviceInfo& info() const override { return inner_->info(); }
  Buffer createBuffer(std::size_t bytes) override {
    if (fires(Fault::Allocation))
      throw Error(ErrorCode::DeviceFailure, context("vkAllocateMemory"),
                  "VK_ERROR_OUT_OF_DEVICE_MEMORY (injected) for " + std::to_string(bytes) + " bytes");
    return inner_->createBuffer(bytes);
  }
  std::unique_ptr<CommandList> createCommandList() override;
  void compile(const std::string& program, const std::string& entry,
               std::array<std::uint32_t, 2> local) override {
    if (fires(Fault::ProgramBuild)) throwBuildFailure(program + "/" + entry);
    inner_->compile(program, entry, local);
  }
  std::vector<std::string> programEntries() const override { return inner_->programEntries(); }
  bool owns(const Buffer& buffer) const override { return inner_->owns(buffer); }

 private:
  friend class FaultyCommandList;
  // Whether the armed fault is `f` and its turn has come (then it disarms,
  // except a lost device, which stays lost).
  bool fires(Fault f) {
    if (fault_ != f) return false;
    if (countdown_-- > 0) return false;
    ++fired_;
    if (f != Fault::DeviceLost) fault_ = Fault::None;
    return true;
  }
  std::string context(const std::string& call) const {
    return std::string(strand::toString(kind())) + ": " + call;
  }
  [[noreturn]] void throwBuildFailure(const std::string& what) const {
    throw Error(ErrorCode::CompileFailure, context("build " + what), "program build failed (injected)");
  }
  [[noreturn]] void throwLost(const std::string& call) const {
    throw Error(ErrorCode::DeviceFailure, context(call), "VK_ERROR_DEVICE_LOST (injected)");
  }

  std::unique_ptr<Backend> inner_;
  Fault fault_ = Fault::None;
  int countdown_ = 0;
  int fired_ = 0;
  std::atomic<bool> lost_{false};
};

class FaultyCommandList final : public CommandList {
 public:
  FaultyCommandList(FaultyBackend& backend, std::unique_ptr<CommandList> inner)
      : backend_(backend), inner_(std::move(inner)) {}
  void upload(const Buffer& dst, const void* src, std::size_t bytes) override {
    inner_->upload(dst, src, bytes);
  }
  void fill(const Buffer& dst, std::uint32_t value) override { inner_->fill(dst, value); }
  void dispatch(const Dispatch& d) override {
    if (backend_.fires(Fault::ProgramBuild)) backend_.throwBuildFailure(d.program + "/" + d.entry);
    inner_->dispatch(d);
  }
  void hostTask(std::function<void()> task) override {
    if (backend_.fires(Fault::ProgramBuild)) backend_.throwBuildFailure("host task");
    inner_->hostTask(std::move(task));
  }
  void barrier() override { inner_->barrier(); }
  void download(const Buffer& src, void* dst, std::size_t bytes) override {
    inner_->download(src, dst, bytes);
  }
  void beginTimer(const std::string& label) override { inner_->beginTimer(label); }
  void endTimer() override { inner_->endTimer(); }
  void submit() override {
    if (backend_.lost_) backend_.throwLost("vkQueueSubmit");
    inner_->submit();  // the frame runs; the loss shows when it is waited for
    if (backend_.fires(Fault::DeviceLost)) backend_.lost_ = true;
  }
  bool ready() override { return backend_.lost_ || inner_->ready(); }
  void wait() override {
    // A lost device's work still ends here (the real driver frees it too);
    // only then is the loss reported, so no buffer is freed under running work.
    inner_->wait();
    if (backend_.lost_) backend_.throwLost("vkWaitForFences");
    if (backend_.fires(Fault::ReadbackTimeout))
      throw Error(ErrorCode::DeviceFailure, backend_.context("wait"),
                  "the frame's readback did not complete in time (injected timeout)");
  }
  std::vector<Timing> timings() const override { return inner_->timings(); }
  void reset() override { inner_->reset(); }

 private:
  FaultyBackend& backend_;
  std::unique_ptr<CommandList> inner_;
};

inline std::unique_ptr<CommandList> FaultyBackend::createCommandList() {
  if (lost_) throwLost("vkAllocateCommandBuffers");
  return std::make_unique<FaultyCommandList>(*this, inner_->createCommandList());
}

}  // namespace strand::test
