// Built cl_programs, one per (program, local size), keyed with the embedded
// source's SHA-256 (which covers its includes). Thread-safe: a program is
// built once even when several threads ask for it at the same time; a failed
// build is remembered and reported again (with the same build log) rather
// than retried.
#pragma once

#include <CL/cl.h>

#include <array>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <string_view>

#include "opencl/opencl_handle.hpp"

namespace strand::opencl {

// "-cl-std=CL1.2 -DLOCAL_X=16 -DLOCAL_Y=16".
std::string buildOptions(std::array<std::uint32_t, 2> local);

// text of file with each line `#include "name"` replaced by the embedded
// kernels/name or shaders/name, recursively (as -I kernels -I shaders), and
// #line directives so build logs name the right file. Textual, before
// preprocessing: include files carry guards. Throws CompileFailure for an
// include that is not embedded or nests too deep (a cycle).
std::string expandIncludes(const std::string& file, std::string_view text);

// Throws InvalidArgument when program (kernels/<program>.cl) or entry is not
// embedded, listing what is.
void requireKnownEntry(const std::string& program, const std::string& entry);

class ProgramCache {
 public:
  ProgramCache(cl_context context, cl_device_id device) : context_(context), device_(device) {}
  ProgramCache(const ProgramCache&) = delete;
  ProgramCache& operator=(const ProgramCache&) = delete;

  // The built program; throws InvalidArgument (unknown program),
  // CompileFailure (with the full build log, or naming a missing include) or
  // DeviceFailure.
  Program get(const std::string& program, std::array<std::uint32_t, 2> local);
  std::size_t size() const;

 private:
  struct Entry {
    std::mutex mutex;
    bool done = false;
    Program program;
    std::string error;  // build log of a failed build
  };
  Program build(const std::string& program, std::array<std::uint32_t, 2> local, std::string* error);

  cl_context context_;
  cl_device_id device_;
  mutable std::mutex mutex_;
  std::map<std::string, std::shared_ptr<Entry>> entries_;
};

}  // namespace strand::opencl
