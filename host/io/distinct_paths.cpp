#include "strand/io/distinct_paths.hpp"

#include <filesystem>
#include <system_error>

#include "strand/error.hpp"

namespace strand::io {
namespace {

bool sameFile(const std::string& a, const std::string& b) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::exists(a, ec) && fs::exists(b, ec) && fs::equivalent(a, b, ec) && !ec) return true;
  const fs::path ca = fs::weakly_canonical(a, ec);
  if (ec) return false;
  const fs::path cb = fs::weakly_canonical(b, ec);
  return !ec && ca == cb;
}

std::string describe(const NamedPath& p) {
  return p.name + " (" + *p.path + ")";
}

}  // namespace

void requireDistinctOutputs(const std::vector<NamedPath>& inputs, const std::vector<NamedPath>& outputs,
                            bool outputsAreFolders) {
  for (std::size_t i = 0; i < outputs.size(); ++i) {
    const NamedPath& out = outputs[i];
    if (!out.path || out.path->empty()) continue;
    for (const NamedPath& in : inputs) {
      if (in.path && !in.path->empty() && sameFile(*out.path, *in.path))
        throw Error(ErrorCode::InvalidArgument, *out.path,
                    out.name + " is the input " + describe(in) + ": refusing to overwrite an input");
    }
    for (std::size_t j = 0; j < i && !outputsAreFolders; ++j) {
      const NamedPath& other = outputs[j];
      if (other.path && !other.path->empty() && sameFile(*out.path, *other.path))
        throw Error(ErrorCode::InvalidArgument, *out.path,
                    out.name + " is also the output " + describe(other) + ": one file cannot hold both");
    }
  }
}

}  // namespace strand::io
