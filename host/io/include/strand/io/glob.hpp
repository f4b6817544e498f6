// File-name wildcards for image-sequence inputs ("frames/*.png"). Our own
// matcher rather than glob(3) or cv::glob, so that the rules are the same on
// every platform and an empty match names the pattern instead of returning
// nothing.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace strand::io {

// True when text holds a wildcard character: '*', '?' or '['.
bool hasWildcards(std::string_view text);

// Shell-style match of one file name (no '/'): '*' any run, '?' any one
// character, "[abc]", "[a-z]", "[!abc]" (or "[^abc]") a set. As in a shell, a
// name starting with '.' is matched only by a pattern starting with '.'.
// A '[' without its ']' matches itself.
bool wildcardMatch(std::string_view pattern, std::string_view name);

// The regular files that match pattern, in natural order (natural_sort.hpp).
// Wildcards are allowed in the last path component only ("dir/*.png", not
// "*/x.png": InvalidArgument). Throws Io naming the pattern when its folder
// does not exist or nothing matches.
std::vector<std::string> expandGlob(const std::string& pattern);

}  // namespace strand::io
