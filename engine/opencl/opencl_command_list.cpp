#include "opencl/opencl_command_list.hpp"

#include <cstring>
#include <utility>

#include "opencl/opencl_buffer.hpp"
#include "opencl/opencl_check.hpp"
#include "opencl/opencl_kernel.hpp"

namespace strand::opencl {

namespace {

std::string sizeName(std::array<std::uint32_t, 2> s) {
  return std::to_string(s[0]) + "x" + std::to_string(s[1]);
}

std::size_t roundUp(std::size_t value, std::size_t multiple) {
  return (value + multiple - 1) / multiple * multiple;
}

cl_ulong profilingValue(cl_event event, cl_profiling_info what, const char* name,
                        const std::string& command) {
  cl_ulong value = 0;
  check(clGetEventProfilingInfo(event, what, sizeof(value), &value, nullptr), "clGetEventProfilingInfo",
        std::string(name) + " of " + command);
  return value;
}

}  // namespace

ClCommandList::ClCommandList(std::shared_ptr<DeviceContext> device) : device_(std::move(device)) {}

ClCommandList::~ClCommandList() {
  if (state_ == State::Submitted) (void)waitForCommands();
}

void ClCommandList::requireRecording(const char* op) const {
  if (state_ != State::Recording) {
    throw Error(ErrorCode::Internal, std::string("opencl: CommandList::") + op,
                "recording after submit() without reset()");
  }
}

void ClCommandList::upload(const Buffer& dst, const void* src, std::size_t bytes) {
  requireRecording("upload");
  const ClBuffer& buffer = requireBuffer(dst, device_->context.get(), "upload");
  require(bytes <= buffer.bytes, ErrorCode::InvalidArgument, "opencl: upload",
          std::to_string(bytes) + " bytes into a buffer of " + std::to_string(buffer.bytes));
  require(src != nullptr || bytes == 0, ErrorCode::InvalidArgument, "opencl: upload", "null source");
  if (bytes == 0) return;
  Command c;
  c.kind = Kind::Upload;
  c.what = "upload of " + std::to_string(bytes) + " bytes";
  c.target = dst;
  c.bytes = bytes;
  c.staging.resize(bytes);
  std::memcpy(c.staging.data(), src, bytes);
  commands_.push_back(std::move(c));
}

void ClCommandList::fill(const Buffer& dst, std::uint32_t value) {
  requireRecording("fill");
  const ClBuffer& buffer = requireBuffer(dst, device_->context.get(), "fill");
  if (buffer.bytes == 0) return;
  Command c;
  c.kind = Kind::Fill;
  c.what = "fill of " + std::to_string(buffer.bytes) + " bytes";
  c.target = dst;
  c.bytes = buffer.allocatedBytes;  // whole words; the allocation is rounded up to them
  c.pattern = value;
  commands_.push_back(std::move(c));
}

cl_kernel ClCommandList::acquireKernel(const Dispatch& d) {
  const std::string key = d.program + "/" + d.entry + "@" + sizeName(d.local);
  auto& pool = kernels_[key];
  std::size_t& used = kernelsUsed_[key];
  if (used == pool.size()) pool.push_back(prepareKernel(*device_, d.program, d.entry, d.local));
  return pool[used++].get();
}

void ClCommandList::dispatch(const Dispatch& d) {
  requireRecording("dispatch");
  const std::string what = "dispatch " + d.program + "/" + d.entry;
  const std::string context = "opencl: " + what;
  const cl_kernel kernel = acquireKernel(d);

  const std::size_t given = d.buffers.size() + d.scalars.size();
  const cl_uint expected = kernelArgCount(kernel);
  if (given != expected) {
    throw Error(ErrorCode::InvalidArgument, context,
                std::to_string(d.buffers.size()) + " buffers + " + std::to_string(d.scalars.size()) +
                    " scalars = " + std::to_string(given) + " arguments, but kernel " +
                    kernelName(d.program, d.entry) + " takes " + std::to_string(expected));
  }
  auto setArg = [&](cl_uint index, std::size_t size, const void* value, const char* kindName) {
    const cl_int err = clSetKernelArg(kernel, index, size, value);
    if (err != CL_SUCCESS) {
      throw Error(ErrorCode::InvalidArgument, context,
                  "clSetKernelArg " + std::to_string(index) + " (" + kindName + "): " + describeError(err));
    }
  };
  cl_uint index = 0;
  for (const Buffer& b : d.buffers) {
    const ClBuffer& buffer =
        requireBuffer(b, device_->context.get(), what + " buffer " + std::to_string(index));
    const cl_mem mem = buffer.mem.get();
    setArg(index++, sizeof(cl_mem), &mem, "buffer");
  }
  for (const ScalarArg& s : d.scalars) {
    if (s.type == ScalarArg::Type::Int) {
      const cl_int v = s.asInt();
      setArg(index++, sizeof(v), &v, "int");
    } else {
      const cl_float v = s.asFloat();
      setArg(index++, sizeof(v), &v, "float");
    }
  }
  if (d.global[0] == 0 || d.global[1] == 0) return;  // nothing to run; still validated

  Command c;
  c.kind = Kind::Dispatch;
  c.local = {d.local[0], d.local[1]};
  c.global = {roundUp(d.global[0], c.local[0]), roundUp(d.global[1], c.local[1])};
  c.what = what + " (global " + sizeName(d.global) + ", local " + sizeName(d.local) + ")";
  Kernel owned;
  check(Kernel::retain(kernel, owned), "clRetainKernel");
  c.kernel = std::move(owned);
  c.arguments = d.buffers;
  commands_.push_back(std::move(c));
}

void ClCommandList::hostTask(std::function<void()> /*task*/) {
  throw Error(ErrorCode::Internal, "opencl: CommandList::hostTask",
              "hostTask is CPU-only; a GPU backend runs dispatches");
}

void ClCommandList::barrier() {
  requireRecording("barrier");
  // One in-order queue: every command starts after the previous one has
  // completed, and its writes are visible to it.
}

void ClCommandList::download(const Buffer& src, void* dst, std::size_t bytes) {
  requireRecording("download");
  const ClBuffer& buffer = requireBuffer(src, device_->context.get(), "download");
  require(bytes <= buffer.bytes, ErrorCode::InvalidArgument, "opencl: download",
          std::to_string(bytes) + " bytes from a buffer of " + std::to_string(buffer.bytes));
  require(dst != nullptr || bytes == 0, ErrorCode::InvalidArgument, "opencl: download", "null destination");
  if (bytes == 0) return;
  Command c;
  c.kind = Kind::Download;
  c.what = "download of " + std::to_string(bytes) + " bytes";
  c.target = src;
  c.host = dst;
  c.bytes = bytes;
  commands_.push_back(std::move(c));
}

void ClCommandList::beginTimer(const std::string& label) {
  requireRecording("beginTimer");
  scopes_.push_back(Scope{label, commands_.size(), commands_.size()});
  openScopes_.push_back(scopes_.size() - 1);
}

void ClCommandList::endTimer() {
  requireRecording("endTimer");
  if (openScopes_.empty()) {
    throw Error(ErrorCode::Internal, "opencl: CommandList::endTimer", "endTimer() without beginTimer()");
  }
  scopes_[openScopes_.back()].last = commands_.size();
  openScopes_.pop_back();
}

void ClCommandList::enqueue(Command& c) {
  const cl_command_queue queue = device_->queue.get();
  const cl_mem mem = c.target ? static_cast<const ClBuffer*>(c.target.impl())->mem.get() : nullptr;
  switch (c.kind) {
    case Kind::Upload:
      check(
          clEnqueueWriteBuffer(queue, mem, CL_FALSE, 0, c.bytes, c.staging.data(), 0, nullptr, c.event.out()),
          "clEnqueueWriteBuffer", c.what);
      break;
    case Kind::Fill:
      check(clEnqueueFillBuffer(queue, mem, &c.pattern, sizeof(c.pattern), 0, c.bytes, 0, nullptr,
                                c.event.out()),
            "clEnqueueFillBuffer", c.what);
      break;
    case Kind::Download:
      check(clEnqueueReadBuffer(queue, mem, CL_FALSE, 0, c.bytes, c.host, 0, nullptr, c.event.out()),
            "clEnqueueReadBuffer", c.what);
      break;
    case Kind::Dispatch:
      check(clEnqueueNDRangeKernel(queue, c.kernel.get(), 2, nullptr, c.global.data(), c.local.data(), 0,
                                   nullptr, c.event.out()),
            "clEnqueueNDRangeKernel", c.what);
      break;
  }
}

void ClCommandList::submit() {
  if (state_ != State::Recording) {
    throw Error(ErrorCode::Internal, "opencl: CommandList::submit", "submit() twice without reset()");
  }
  if (!openScopes_.empty()) {
    throw Error(ErrorCode::Internal, "opencl: CommandList::submit",
                "timer '" + scopes_[openScopes_.back()].label + "' was not ended before submit()");
  }
  std::lock_guard lock(device_->submitMutex);
  // From here on the destructor and reset() wait for what was enqueued.
  state_ = State::Submitted;
  try {
    for (Command& c : commands_) {
      enqueue(c);
      ++enqueued_;
    }
  } catch (const Error& e) {
    error_ = e;  // wait() reports it too
    (void)clFlush(device_->queue.get());
    throw;
  }
  check(clFlush(device_->queue.get()), "clFlush");
}

bool ClCommandList::ready() {
  if (state_ == State::Recording) {
    throw Error(ErrorCode::Internal, "opencl: CommandList::ready", "ready() before submit()");
  }
  if (state_ == State::Done || enqueued_ == 0) return true;
  cl_int status = CL_COMPLETE;
  check(clGetEventInfo(commands_[enqueued_ - 1].event.get(), CL_EVENT_COMMAND_EXECUTION_STATUS,
                       sizeof(status), &status, nullptr),
        "clGetEventInfo", "CL_EVENT_COMMAND_EXECUTION_STATUS");
  return status == CL_COMPLETE || status < 0;  // a failure is "done": wait() reports it
}

std::optional<Error> ClCommandList::waitForCommands() noexcept {
  std::optional<Error> first;
  try {
    for (std::size_t i = 0; i < enqueued_; ++i) {
      const Command& c = commands_[i];
      const cl_event event = c.event.get();
      const cl_int waited = clWaitForEvents(1, &event);
      cl_int status = CL_COMPLETE;
      const cl_int queried =
          clGetEventInfo(event, CL_EVENT_COMMAND_EXECUTION_STATUS, sizeof(status), &status, nullptr);
      if (first) continue;
      if (queried == CL_SUCCESS && status < 0) {
        first =
            Error(ErrorCode::DeviceFailure, "opencl: " + c.what, describeError(status) + " on the device");
      } else if (waited != CL_SUCCESS) {
        first = Error(ErrorCode::DeviceFailure, "opencl: clWaitForEvents",
                      describeError(waited) + " for " + c.what);
      } else if (queried != CL_SUCCESS) {
        first = Error(ErrorCode::DeviceFailure, "opencl: clGetEventInfo",
                      describeError(queried) + " for " + c.what);
      }
    }
  } catch (...) {
    // Only an allocation of an error message can throw here; keep waiting
    // semantics by finishing the queue.
    (void)clFinish(device_->queue.get());
  }
  return first;
}

std::vector<Timing> ClCommandList::measure() const {
  std::vector<Timing> out;
  out.reserve(scopes_.size());
  for (const Scope& s : scopes_) {
    Timing t;
    t.label = s.label;
    if (s.last > s.first) {
      const cl_ulong start = profilingValue(commands_[s.first].event.get(), CL_PROFILING_COMMAND_START,
                                            "CL_PROFILING_COMMAND_START", commands_[s.first].what);
      const cl_ulong end = profilingValue(commands_[s.last - 1].event.get(), CL_PROFILING_COMMAND_END,
                                          "CL_PROFILING_COMMAND_END", commands_[s.last - 1].what);
      t.ms = end > start ? static_cast<double>(end - start) * 1e-6 : 0.0;
    }
    out.push_back(std::move(t));
  }
  return out;
}

void ClCommandList::wait() {
  if (state_ == State::Recording) {
    throw Error(ErrorCode::Internal, "opencl: CommandList::wait", "wait() before submit()");
  }
  if (state_ == State::Submitted) {
    std::optional<Error> failure = waitForCommands();
    state_ = State::Done;
    if (!error_ && failure) error_ = std::move(failure);
    if (!error_) {
      try {
        timings_ = measure();
      } catch (const Error& e) {
        error_ = e;
      }
    }
  }
  if (error_) throw *error_;
}

std::vector<Timing> ClCommandList::timings() const {
  return timings_;
}

void ClCommandList::reset() {
  if (state_ == State::Submitted) (void)waitForCommands();
  state_ = State::Recording;
  commands_.clear();
  enqueued_ = 0;
  scopes_.clear();
  openScopes_.clear();
  timings_.clear();
  error_.reset();
  kernelsUsed_.clear();
}

}  // namespace strand::opencl
