#include "strand/io/output_folder.hpp"

#include <cstdio>
#include <filesystem>
#include <system_error>

#include "strand/error.hpp"

namespace strand::io {

void ensureOutputFolder(const std::string& path, const std::string& what) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::is_directory(path, ec)) return;
  require(!fs::exists(path, ec), ErrorCode::Io, what, path + " is a file; expected a folder");
  fs::create_directories(path, ec);
  require(!ec && fs::is_directory(path), ErrorCode::Io, what,
          "cannot create the folder " + path + (ec ? ": " + ec.message() : ""));
}

std::string frameFileName(int index, const std::string& what, const std::string& extension) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "frame_%06d_", index);
  return buf + what + extension;
}

}  // namespace strand::io
