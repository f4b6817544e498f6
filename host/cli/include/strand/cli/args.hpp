// A small command-line parser: positional arguments plus --name [value]
// options. Unknown options and missing values are errors (exit code 2).
#pragma once

#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

namespace strand::cli {

class Args {
 public:
  // valued: options that take a value; flags: options that do not.
  Args(int argc, char** argv, int first, const std::set<std::string>& valued,
       const std::set<std::string>& flags);
  const std::vector<std::string>& positional() const { return positional_; }
  bool flag(const std::string& name) const { return flags_.count(name) > 0; }
  std::optional<std::string> value(const std::string& name) const;
  std::string value(const std::string& name, const std::string& fallback) const;
  float number(const std::string& name, float fallback) const;
  int integer(const std::string& name, int fallback) const;

 private:
  std::vector<std::string> positional_;
  std::set<std::string> flags_;
  std::map<std::string, std::string> values_;
};

float parseFloat(const std::string& text, const std::string& what);
int parseInt(const std::string& text, const std::string& what);
std::vector<float> parseFloatList(const std::string& text, const std::string& what);
// "640x480" -> {640, 480}
std::pair<int, int> parseSize(const std::string& text);

}  // namespace strand::cli
