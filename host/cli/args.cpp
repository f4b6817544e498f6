#include "strand/cli/args.hpp"

#include <cmath>
#include <cstdlib>

#include "strand/error.hpp"

namespace strand::cli {

Args::Args(int argc, char** argv, int first, const std::set<std::string>& valued,
           const std::set<std::string>& flags) {
  for (int i = first; i < argc; ++i) {
    std::string a = argv[i];
    if (a.rfind("--", 0) == 0 && a.size() > 2) {
      const std::string name = a.substr(2);
      if (flags.count(name)) {
        flags_.insert(name);
      } else if (valued.count(name)) {
        require(i + 1 < argc, ErrorCode::InvalidArgument, "--" + name, "option needs a value");
        values_[name] = argv[++i];
      } else {
        throw Error(ErrorCode::InvalidArgument, a, "unknown option");
      }
    } else {
      positional_.push_back(a);
    }
  }
}

std::optional<std::string> Args::value(const std::string& name) const {
  auto it = values_.find(name);
  if (it == values_.end()) return std::nullopt;
  return it->second;
}

std::string Args::value(const std::string& name, const std::string& fallback) const {
  return value(name).value_or(fallback);
}

float Args::number(const std::string& name, float fallback) const {
  auto v = value(name);
  return v ? parseFloat(*v, "--" + name) : fallback;
}

int Args::integer(const std::string& name, int fallback) const {
  auto v = value(name);
  return v ? parseInt(*v, "--" + name) : fallback;
}

float parseFloat(const std::string& text, const std::string& what) {
  char* end = nullptr;
  const float v = std::strtof(text.c_str(), &end);
  require(!text.empty() && end && *end == '\0' && std::isfinite(v), ErrorCode::InvalidArgument, what,
          "expected a number, got '" + text + "'");
  return v;
}

int parseInt(const std::string& text, const std::string& what) {
  char* end = nullptr;
  const long v = std::strtol(text.c_str(), &end, 10);
  require(!text.empty() && end && *end == '\0' && v >= -1000000000L && v <= 1000000000L,
          ErrorCode::InvalidArgument, what, "expected an integer, got '" + text + "'");
  return static_cast<int>(v);
}

std::vector<float> parseFloatList(const std::string& text, const std::string& what) {
  std::vector<float> out;
  std::size_t start = 0;
  while (start <= text.size()) {
    const std::size_t comma = text.find(',', start);
    const std::string item =
        text.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    out.push_back(parseFloat(item, what));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return out;
}

std::pair<int, int> parseSize(const std::string& text) {
  const std::size_t x = text.find('x');
  require(x != std::string::npos, ErrorCode::InvalidArgument, "--size", "expected WxH, got '" + text + "'");
  const int w = parseInt(text.substr(0, x), "--size"), h = parseInt(text.substr(x + 1), "--size");
  require(w > 0 && h > 0, ErrorCode::InvalidArgument, "--size", "width and height must be positive");
  return {w, h};
}

}  // namespace strand::cli
