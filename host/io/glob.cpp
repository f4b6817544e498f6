#include "strand/io/glob.hpp"

#include <filesystem>
#include <system_error>

#include "strand/error.hpp"
#include "strand/io/natural_sort.hpp"

namespace strand::io {

namespace fs = std::filesystem;

bool hasWildcards(std::string_view text) {
  return text.find_first_of("*?[") != std::string_view::npos;
}

namespace {

// Matches name[0] against the set that starts at pattern[p] == '['. Returns
// the index after the closing ']', or npos when the set is not closed (then
// the '[' is an ordinary character).
std::size_t matchSet(std::string_view pattern, std::size_t p, char c, bool& matched) {
  std::size_t q = p + 1;
  bool negate = false;
  if (q < pattern.size() && (pattern[q] == '!' || pattern[q] == '^')) {
    negate = true;
    ++q;
  }
  bool hit = false;
  bool first = true;
  for (; q < pattern.size(); ++q) {
    if (pattern[q] == ']' && !first) {
      matched = hit != negate;
      return q + 1;
    }
    first = false;
    if (q + 2 < pattern.size() && pattern[q + 1] == '-' && pattern[q + 2] != ']') {
      if (static_cast<unsigned char>(pattern[q]) <= static_cast<unsigned char>(c) &&
          static_cast<unsigned char>(c) <= static_cast<unsigned char>(pattern[q + 2]))
        hit = true;
      q += 2;
    } else if (pattern[q] == c) {
      hit = true;
    }
  }
  return std::string_view::npos;
}

}  // namespace

bool wildcardMatch(std::string_view pattern, std::string_view name) {
  if (!name.empty() && name[0] == '.' && (pattern.empty() || pattern[0] != '.')) return false;
  // Iterative matching with one backtrack point for the last '*': linear in
  // practice, no recursion.
  std::size_t p = 0, n = 0;
  std::size_t starP = std::string_view::npos, starN = 0;
  while (n < name.size()) {
    if (p < pattern.size()) {
      const char pc = pattern[p];
      if (pc == '*') {
        starP = p++;
        starN = n;
        continue;
      }
      if (pc == '?') {
        ++p;
        ++n;
        continue;
      }
      if (pc == '[') {
        bool matched = false;
        const std::size_t after = matchSet(pattern, p, name[n], matched);
        if (after != std::string_view::npos) {
          if (matched) {
            p = after;
            ++n;
            continue;
          }
        } else if (name[n] == '[') {
          ++p;
          ++n;
          continue;
        }
      } else if (pc == name[n]) {
        ++p;
        ++n;
        continue;
      }
    }
    if (starP == std::string_view::npos) return false;
    p = starP + 1;
    n = ++starN;
  }
  while (p < pattern.size() && pattern[p] == '*') ++p;
  return p == pattern.size();
}

std::vector<std::string> expandGlob(const std::string& pattern) {
  const fs::path path(pattern);
  const std::string namePattern = path.filename().string();
  const fs::path folder = path.has_parent_path() ? path.parent_path() : fs::path(".");
  require(!namePattern.empty(), ErrorCode::InvalidArgument, pattern,
          "the pattern ends in a folder separator; give a file-name pattern such as dir/*.png");
  require(!hasWildcards(path.parent_path().string()), ErrorCode::InvalidArgument, pattern,
          "wildcards are supported in the file name only, not in the folders above it");
  std::error_code ec;
  require(fs::is_directory(folder, ec), ErrorCode::Io, pattern,
          "no such folder '" + folder.string() + "' for the pattern");
  std::vector<std::string> names;
  for (fs::directory_iterator it(folder, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    std::error_code fileEc;
    if (wildcardMatch(namePattern, name) && it->is_regular_file(fileEc)) names.push_back(name);
  }
  require(!ec, ErrorCode::Io, pattern, "cannot list folder '" + folder.string() + "': " + ec.message());
  require(!names.empty(), ErrorCode::Io, pattern, "no file matches the pattern");
  naturalSort(names);
  std::vector<std::string> files;
  files.reserve(names.size());
  // Keep the folder as the user wrote it ("frames/1.png", not "./frames/1.png").
  for (const auto& name : names) files.push_back(path.has_parent_path() ? (folder / name).string() : name);
  return files;
}

}  // namespace strand::io
