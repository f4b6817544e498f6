// Programs embedded into the binary at build time: SPIR-V compiled from
// shaders/*.comp (one blob per program entry), the OpenCL C sources of
// kernels/*.cl (one per program) and the files they #include
// (kernels/*.clh, shaders/*.glsl). Generated sources live in the build tree.
#pragma once

#include <cstddef>
#include <span>
#include <string>

namespace strand::gpu {

struct EmbeddedProgram {
  const char* name;           // SPIR-V: "<program>/<entry>"; OpenCL: "<program>"; include: its path
  const unsigned char* data;  // SPIR-V words, or the OpenCL C text (not NUL-terminated in size)
  std::size_t size;           // bytes
  const char* sha256;         // of the contents; an OpenCL program's also covers its includes
};

struct ProgramEntry {
  const char* program;  // file stem, e.g. "frangi"
  const char* entry;    // e.g. "rows"
};

// SPIR-V blobs are named "<program>/<entry>"; OpenCL sources "<program>".
std::span<const EmbeddedProgram> spirvPrograms();
std::span<const EmbeddedProgram> openclSources();
// The files OpenCL sources include, named by path: "shaders/frangi_math.glsl".
std::span<const EmbeddedProgram> openclIncludes();
// Every program entry; the build checks that .comp and .cl declare the same.
std::span<const ProgramEntry> programEntryTable();

// Looks a program up by name; throws Internal when it is not embedded.
const EmbeddedProgram& findSpirv(const std::string& program, const std::string& entry);
const EmbeddedProgram& findOpenclSource(const std::string& program);

}  // namespace strand::gpu
