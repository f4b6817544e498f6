#include "strand/io/json.hpp"

#include <charconv>
#include <cmath>

namespace strand::io {

std::string dumpJson(const Json& j, int indent) {
  return j.dump(indent, ' ', false, Json::error_handler_t::replace);
}

double jsonFloat(float v) {
  if (!std::isfinite(v)) return static_cast<double>(v);
  char buf[32];
  const auto printed = std::to_chars(buf, buf + sizeof buf, v);
  double d = static_cast<double>(v);
  std::from_chars(buf, printed.ptr, d);
  return d;
}

}  // namespace strand::io
