#include "settings_parse.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>

#include "strand/error.hpp"

namespace strand::gst {

std::vector<float> parseSigmas(const std::string& text) {
  std::vector<float> out;
  const auto bad = [&] {
    return Error(ErrorCode::InvalidArgument, "sigmas",
                 "'" + text + "' is not a comma-separated list of numbers");
  };
  std::size_t start = 0;
  while (start <= text.size()) {
    const std::size_t comma = std::min(text.find(',', start), text.size());
    const std::string item = text.substr(start, comma - start);
    char* end = nullptr;
    errno = 0;
    const float v = std::strtof(item.c_str(), &end);
    if (item.empty() || errno != 0 || !std::isfinite(v)) throw bad();
    while (*end == ' ') ++end;
    if (*end != '\0') throw bad();
    out.push_back(v);
    start = comma + 1;
  }
  return out;
}

bool settableNow(GstElement* element, GParamSpec* pspec) {
  if (!(pspec->flags & GST_PARAM_MUTABLE_READY)) return true;
  GST_OBJECT_LOCK(element);
  const GstState state = GST_STATE(element);
  GST_OBJECT_UNLOCK(element);
  if (state <= GST_STATE_READY) return true;
  g_warning("%s: property '%s' can only be set in the NULL or READY state; ignored",
            GST_ELEMENT_NAME(element), pspec->name);
  return false;
}

}  // namespace strand::gst
