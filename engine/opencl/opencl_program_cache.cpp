#include "opencl/opencl_program_cache.hpp"

#include "gpu/embedded_programs.hpp"
#include "opencl/opencl_check.hpp"
#include "opencl/opencl_device.hpp"
#include "strand/error.hpp"

namespace strand::opencl {

namespace {

std::string localName(std::array<std::uint32_t, 2> local) {
  return std::to_string(local[0]) + "x" + std::to_string(local[1]);
}

const gpu::EmbeddedProgram* findSource(const std::string& program) {
  for (const auto& p : gpu::openclSources()) {
    if (program == p.name) return &p;
  }
  return nullptr;
}

std::string buildLog(cl_program program, cl_device_id device) {
  std::size_t size = 0;
  if (clGetProgramBuildInfo(program, device, CL_PROGRAM_BUILD_LOG, 0, nullptr, &size) != CL_SUCCESS) {
    return "(no build log: clGetProgramBuildInfo failed)";
  }
  std::string log(size, '\0');
  if (size > 0 &&
      clGetProgramBuildInfo(program, device, CL_PROGRAM_BUILD_LOG, size, log.data(), nullptr) != CL_SUCCESS) {
    return "(no build log: clGetProgramBuildInfo failed)";
  }
  while (!log.empty() && (log.back() == '\0' || log.back() == '\n')) log.pop_back();
  return log.empty() ? "(empty build log)" : log;
}

std::string knownPrograms() {
  std::string known;
  for (const auto& p : gpu::openclSources()) known += std::string(known.empty() ? "" : ", ") + p.name;
  return known.empty() ? "none" : known;
}

const gpu::EmbeddedProgram& requireSource(const std::string& program, const std::string& entry) {
  const gpu::EmbeddedProgram* source = findSource(program);
  if (source == nullptr) {
    throw Error(ErrorCode::InvalidArgument, "opencl: program " + program + (entry.empty() ? "" : "/" + entry),
                "no embedded kernels/" + program + ".cl (embedded: " + knownPrograms() + ")");
  }
  return *source;
}

}  // namespace

std::string buildOptions(std::array<std::uint32_t, 2> local) {
  return "-cl-std=CL1.2 -DLOCAL_X=" + std::to_string(local[0]) + " -DLOCAL_Y=" + std::to_string(local[1]);
}

void requireKnownEntry(const std::string& program, const std::string& entry) {
  requireSource(program, entry);
  std::string entries;
  for (const auto& row : gpu::programEntryTable()) {
    if (program != row.program) continue;
    if (entry == row.entry) return;
    entries += std::string(entries.empty() ? "" : ", ") + row.entry;
  }
  throw Error(ErrorCode::InvalidArgument, "opencl: program " + program + "/" + entry,
              "kernels/" + program + ".cl declares no entry '" + entry +
                  "' (entries: " + (entries.empty() ? "none" : entries) + ")");
}

Program ProgramCache::get(const std::string& program, std::array<std::uint32_t, 2> local) {
  const gpu::EmbeddedProgram& source = requireSource(program, "");
  const std::string key = program + "|" + source.sha256 + "|" + localName(local);
  std::shared_ptr<Entry> entry;
  {
    std::lock_guard lock(mutex_);
    auto& slot = entries_[key];
    if (!slot) slot = std::make_shared<Entry>();
    entry = slot;
  }
  std::lock_guard lock(entry->mutex);
  if (!entry->done) {
    entry->program = build(program, local, &entry->error);
    entry->done = true;  // also for a failed build: the source will not change
  }
  if (!entry->error.empty()) {
    throw Error(ErrorCode::CompileFailure,
                "opencl: clBuildProgram " + program + " (local " + localName(local) + ")", entry->error);
  }
  return entry->program;
}

std::size_t ProgramCache::size() const {
  std::lock_guard lock(mutex_);
  return entries_.size();
}

Program ProgramCache::build(const std::string& program, std::array<std::uint32_t, 2> local,
                            std::string* error) {
  const gpu::EmbeddedProgram& source = requireSource(program, "");
  const char* text = reinterpret_cast<const char*>(source.data);
  const std::size_t length = source.size;
  cl_int err = CL_SUCCESS;
  Program built = Program::adopt(clCreateProgramWithSource(context_, 1, &text, &length, &err));
  check(err, "clCreateProgramWithSource", "kernels/" + program + ".cl");
  const std::string options = buildOptions(local);
  err = clBuildProgram(built.get(), 1, &device_, options.c_str(), nullptr, nullptr);
  if (err == CL_BUILD_PROGRAM_FAILURE || err == CL_INVALID_BUILD_OPTIONS ||
      err == CL_COMPILER_NOT_AVAILABLE) {
    std::string deviceName = "device";
    try {
      deviceName = deviceString(device_, CL_DEVICE_NAME, "CL_DEVICE_NAME");
    } catch (const Error&) {
    }
    *error = describeError(err) + " building kernels/" + program + ".cl with '" + options + "' for " +
             deviceName + ":\n" + buildLog(built.get(), device_);
    return {};
  }
  check(err, "clBuildProgram", "kernels/" + program + ".cl");
  return built;
}

}  // namespace strand::opencl
