// Copies a string into a fixed C char array, truncated and NUL-terminated.
#pragma once

#include <algorithm>
#include <cstring>
#include <string>

namespace strand::capi {

template <std::size_t N>
void copyText(char (&dst)[N], const std::string& src) {
  const std::size_t n = std::min(src.size(), N - 1);
  std::memcpy(dst, src.data(), n);
  dst[n] = '\0';
}

}  // namespace strand::capi
