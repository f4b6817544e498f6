// JSON Lines input (one JSON object per line): the trackers' tracks and the
// generators' truth files.
#pragma once

#include <functional>
#include <string>

#include "strand/io/json.hpp"

namespace strand::io {

// Where a record is, so that an error names the file and the line.
struct JsonLine {
  std::string path;
  int number = 0;
  // Io error, context the path, message "line N: ...".
  [[noreturn]] void fail(const std::string& message) const;
  void check(bool ok, const std::string& message) const {
    if (!ok) fail(message);
  }
};

// Calls onRecord(object, line) for every non-blank line. The file is read
// through readTextFile (a regular file, the text size cap); a line that is
// not valid JSON or not an object, and a file with no record, are Io errors.
void readJsonLines(const std::string& path, const std::string& what,
                   const std::function<void(const Json&, const JsonLine&)>& onRecord);

}  // namespace strand::io
