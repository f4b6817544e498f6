#include "opencl/opencl_program_cache.hpp"

#include <algorithm>

#include "gpu/embedded_programs.hpp"
#include "opencl/opencl_check.hpp"
#include "opencl/opencl_device.hpp"
#include "strand/error.hpp"

namespace strand::opencl {

namespace {

constexpr int kMaxIncludeDepth = 16;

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

std::string knownIncludes() {
  std::string known;
  for (const auto& p : gpu::openclIncludes()) known += std::string(known.empty() ? "" : ", ") + p.name;
  return known.empty() ? "none" : known;
}

// The include whose file name (after the last '/') is name.
const gpu::EmbeddedProgram* findInclude(std::string_view name) {
  for (const auto& p : gpu::openclIncludes()) {
    const std::string_view path = p.name;
    if (path.substr(path.rfind('/') + 1) == name) return &p;
  }
  return nullptr;
}

std::string_view skipBlanks(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  return s;
}

// True for a line `#include ...` (blanks allowed before and after '#'),
// setting *name to the text between the quotes; the same rule as
// cmake/embed_files.cmake, which has already rejected other forms.
bool parseInclude(std::string_view line, std::string_view* name) {
  line = skipBlanks(line);
  if (line.empty() || line.front() != '#') return false;
  line = skipBlanks(line.substr(1));
  if (!line.starts_with("include")) return false;
  line = skipBlanks(line.substr(7));
  const std::size_t close =
      line.size() > 1 && line.front() == '"' ? line.find('"', 1) : std::string_view::npos;
  *name = close == std::string_view::npos ? std::string_view{} : line.substr(1, close - 1);
  return true;
}

void expandInto(const std::string& file, std::string_view text, int depth, std::string* out) {
  *out += "#line 1 \"" + file + "\"\n";
  std::size_t lineNo = 0;
  while (!text.empty()) {
    const std::size_t end = std::min(text.find('\n'), text.size());
    const std::string_view line = text.substr(0, end);
    text.remove_prefix(std::min(end + 1, text.size()));
    ++lineNo;
    std::string_view name;
    if (!parseInclude(line, &name)) {
      out->append(line);
      out->push_back('\n');
      continue;
    }
    const std::string where = "opencl: " + file + ":" + std::to_string(lineNo);
    if (name.empty()) {
      throw Error(ErrorCode::CompileFailure, where, "only #include \"name\" is supported");
    }
    const gpu::EmbeddedProgram* include = findInclude(name);
    if (include == nullptr) {
      throw Error(
          ErrorCode::CompileFailure, where,
          "#include \"" + std::string(name) + "\" is not embedded (embedded: " + knownIncludes() + ")");
    }
    if (depth >= kMaxIncludeDepth) {
      throw Error(ErrorCode::CompileFailure, where,
                  "#include \"" + std::string(name) + "\" nests deeper than " +
                      std::to_string(kMaxIncludeDepth) + " (an include cycle?)");
    }
    expandInto(include->name, {reinterpret_cast<const char*>(include->data), include->size}, depth + 1, out);
    *out += "#line " + std::to_string(lineNo + 1) + " \"" + file + "\"\n";
  }
}

}  // namespace

std::string expandIncludes(const std::string& file, std::string_view text) {
  std::string out;
  expandInto(file, text, 0, &out);
  return out;
}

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
  const std::string file = "kernels/" + program + ".cl";
  const std::string expanded =
      expandIncludes(file, {reinterpret_cast<const char*>(source.data), source.size});
  const char* text = expanded.data();
  const std::size_t length = expanded.size();
  cl_int err = CL_SUCCESS;
  Program built = Program::adopt(clCreateProgramWithSource(context_, 1, &text, &length, &err));
  check(err, "clCreateProgramWithSource", file);
  const std::string options = buildOptions(local);
  err = clBuildProgram(built.get(), 1, &device_, options.c_str(), nullptr, nullptr);
  if (err == CL_BUILD_PROGRAM_FAILURE || err == CL_INVALID_BUILD_OPTIONS ||
      err == CL_COMPILER_NOT_AVAILABLE) {
    std::string deviceName = "device";
    try {
      deviceName = deviceString(device_, CL_DEVICE_NAME, "CL_DEVICE_NAME");
    } catch (const Error&) {
    }
    *error = describeError(err) + " building " + file + " with '" + options + "' for " + deviceName + ":\n" +
             buildLog(built.get(), device_);
    return {};
  }
  check(err, "clBuildProgram", file);
  return built;
}

}  // namespace strand::opencl
