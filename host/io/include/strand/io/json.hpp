// Minimal JSON output (objects, arrays, strings, numbers, booleans) for the
// machine-readable command outputs. Keys keep insertion order.
#pragma once

#include <string>
#include <utility>
#include <vector>

namespace strand::io {

class Json {
 public:
  static Json object();
  static Json array();
  static Json string(const std::string& s);
  static Json number(double v);
  static Json boolean(bool b);
  Json& set(const std::string& key, Json value);
  Json& set(const std::string& key, const std::string& value) { return set(key, string(value)); }
  Json& set(const std::string& key, const char* value) { return set(key, string(value)); }
  Json& set(const std::string& key, double value) { return set(key, number(value)); }
  Json& set(const std::string& key, int value) { return set(key, number(value)); }
  Json& set(const std::string& key, bool value) { return set(key, boolean(value)); }
  Json& push(Json value);
  std::string dump(int indent = -1) const;

 private:
  enum class Kind { Object, Array, Raw };
  Kind kind_ = Kind::Raw;
  std::string raw_;
  std::vector<std::pair<std::string, Json>> items_;
  void write(std::string& out, int indent, int depth) const;
};

std::string jsonEscape(const std::string& s);

}  // namespace strand::io
