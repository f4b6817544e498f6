// CommandList on one in-order OpenCL queue. Commands are recorded into a
// vector and enqueued by submit() as one contiguous run (the backend's submit
// mutex keeps lists submitted from several threads apart), so that timer
// scopes time only their own commands. Every check that can fail at record
// time does (unknown program, bad local size, wrong argument count, foreign
// buffer, build error): dispatch() sets the kernel arguments at once, on a
// kernel object this list owns, so no cl_kernel is shared between threads.
//
// State machine: recording --submit()--> submitted --wait()--> done
//                 ^---------------------- reset() ------------------'
// Recording after submit() without reset(), submit() twice, ready()/wait()
// before submit(), endTimer() without beginTimer() and submit() with an open
// timer are bugs: Error(Internal). wait() may be called any number of times
// and rethrows the same error each time until reset(). reset() (and the
// destructor) first waits for work still in flight, so staging memory and
// download targets are never used after they are gone.
#pragma once

#include <CL/cl.h>

#include <array>
#include <cstddef>
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "opencl/opencl_context.hpp"
#include "opencl/opencl_handle.hpp"
#include "strand/backend.hpp"
#include "strand/error.hpp"

namespace strand::opencl {

class ClCommandList final : public CommandList {
 public:
  explicit ClCommandList(std::shared_ptr<DeviceContext> device);
  ~ClCommandList() override;
  ClCommandList(const ClCommandList&) = delete;
  ClCommandList& operator=(const ClCommandList&) = delete;

  void upload(const Buffer& dst, const void* src, std::size_t bytes) override;
  void fill(const Buffer& dst, std::uint32_t value) override;
  void dispatch(const Dispatch& d) override;
  void hostTask(std::function<void()> task) override;  // throws Internal: CPU-only
  void barrier() override;                             // in-order queue: nothing to do
  void download(const Buffer& src, void* dst, std::size_t bytes) override;
  void beginTimer(const std::string& label) override;
  void endTimer() override;
  void submit() override;
  bool ready() override;
  void wait() override;
  // One Timing per scope in beginTimer() order; empty until wait() succeeds.
  std::vector<Timing> timings() const override;
  void reset() override;

 private:
  enum class State { Recording, Submitted, Done };
  enum class Kind { Upload, Fill, Dispatch, Download };
  struct Command {
    Kind kind = Kind::Upload;
    std::string what;                    // for error messages
    Buffer target;                       // upload/fill/download: keeps the memory alive
    std::vector<unsigned char> staging;  // upload: the caller's bytes, copied at record time
    void* host = nullptr;                // download destination
    std::size_t bytes = 0;
    std::uint32_t pattern = 0;      // fill
    Kernel kernel;                  // dispatch: arguments already set
    std::vector<Buffer> arguments;  // dispatch: keeps the memory alive
    std::array<std::size_t, 2> global{};
    std::array<std::size_t, 2> local{};
    Event event;
  };
  struct Scope {
    std::string label;
    std::size_t first = 0;  // index of its first command
    std::size_t last = 0;   // one past its last command
  };

  void requireRecording(const char* op) const;
  cl_kernel acquireKernel(const Dispatch& d);
  void enqueue(Command& command);
  // Waits for every enqueued command; the first failure, if any.
  std::optional<Error> waitForCommands() noexcept;
  std::vector<Timing> measure() const;

  std::shared_ptr<DeviceContext> device_;
  State state_ = State::Recording;
  std::vector<Command> commands_;
  std::size_t enqueued_ = 0;
  std::vector<Scope> scopes_;
  std::vector<std::size_t> openScopes_;
  std::vector<Timing> timings_;
  std::optional<Error> error_;
  // Kernel objects of this list, per "program/entry@LXxLY": the n-th dispatch
  // of a key in one recording uses the n-th object, so arguments set at
  // record time stay put until submit(); reset() hands them out again.
  std::map<std::string, std::vector<Kernel>> kernels_;
  std::map<std::string, std::size_t> kernelsUsed_;
};

}  // namespace strand::opencl
