#include "strand/io/json.hpp"

#include <cmath>
#include <cstdio>

namespace strand::io {

std::string jsonEscape(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    switch (c) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\t':
        out += "\\t";
        break;
      case '\r':
        out += "\\r";
        break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04x", c);
          out += buf;
        } else {
          out += c;
        }
    }
  }
  return out + "\"";
}

Json Json::object() {
  Json j;
  j.kind_ = Kind::Object;
  return j;
}
Json Json::array() {
  Json j;
  j.kind_ = Kind::Array;
  return j;
}
Json Json::string(const std::string& s) {
  Json j;
  j.raw_ = jsonEscape(s);
  return j;
}
Json Json::number(double v) {
  Json j;
  if (!std::isfinite(v)) {
    j.raw_ = "null";
  } else {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.6g", v);
    j.raw_ = buf;
  }
  return j;
}
Json Json::boolean(bool b) {
  Json j;
  j.raw_ = b ? "true" : "false";
  return j;
}

Json& Json::set(const std::string& key, Json value) {
  for (auto& [k, v] : items_) {
    if (k == key) {
      v = std::move(value);
      return *this;
    }
  }
  items_.emplace_back(key, std::move(value));
  return *this;
}

Json& Json::push(Json value) {
  items_.emplace_back(std::string(), std::move(value));
  return *this;
}

void Json::write(std::string& out, int indent, int depth) const {
  if (kind_ == Kind::Raw) {
    out += raw_;
    return;
  }
  const bool obj = kind_ == Kind::Object;
  out += obj ? '{' : '[';
  const std::string pad =
      indent >= 0 ? "\n" + std::string(static_cast<std::size_t>(indent * (depth + 1)), ' ') : "";
  for (std::size_t i = 0; i < items_.size(); ++i) {
    if (i) out += indent >= 0 ? "," : ", ";
    out += pad;
    if (obj) out += jsonEscape(items_[i].first) + ": ";
    items_[i].second.write(out, indent, depth + 1);
  }
  if (indent >= 0 && !items_.empty())
    out += "\n" + std::string(static_cast<std::size_t>(indent * depth), ' ');
  out += obj ? '}' : ']';
}

std::string Json::dump(int indent) const {
  std::string out;
  write(out, indent, 0);
  return out;
}

}  // namespace strand::io
