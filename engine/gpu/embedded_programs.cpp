#include "gpu/embedded_programs.hpp"

#include "strand/error.hpp"

namespace strand::gpu {

const EmbeddedProgram& findSpirv(const std::string& program, const std::string& entry) {
  const std::string name = program + "/" + entry;
  for (const auto& p : spirvPrograms()) {
    if (name == p.name) return p;
  }
  throw Error(ErrorCode::Internal, "findSpirv", "no embedded SPIR-V for " + name);
}

const EmbeddedProgram& findOpenclSource(const std::string& program) {
  for (const auto& p : openclSources()) {
    if (program == p.name) return p;
  }
  throw Error(ErrorCode::Internal, "findOpenclSource", "no embedded OpenCL program " + program);
}

}  // namespace strand::gpu
