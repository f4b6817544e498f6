#include "strand/io/json_lines.hpp"

#include <algorithm>
#include <cctype>
#include <sstream>

#include "strand/error.hpp"
#include "strand/io/checked_file.hpp"

namespace strand::io {

void JsonLine::fail(const std::string& message) const {
  throw Error(ErrorCode::Io, path, "line " + std::to_string(number) + ": " + message);
}

void readJsonLines(const std::string& path, const std::string& what,
                   const std::function<void(const Json&, const JsonLine&)>& onRecord) {
  std::istringstream in(readTextFile(path, what));
  std::string text;
  int number = 0, records = 0;
  while (std::getline(in, text)) {
    ++number;
    if (std::all_of(text.begin(), text.end(), [](unsigned char c) { return std::isspace(c) != 0; })) continue;
    const JsonLine at{path, number};
    const Json j = Json::parse(text, nullptr, false);
    at.check(!j.is_discarded(), "not valid JSON");
    at.check(j.is_object(), "not a JSON object");
    onRecord(j, at);
    ++records;
  }
  require(records > 0, ErrorCode::Io, path, "no records (empty file)");
}

}  // namespace strand::io
