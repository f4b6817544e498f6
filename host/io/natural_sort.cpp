#include "strand/io/natural_sort.hpp"

#include <algorithm>
#include <cstddef>

namespace strand::io {

namespace {

bool isDigit(char c) {
  return c >= '0' && c <= '9';
}

unsigned char lower(char c) {
  const auto u = static_cast<unsigned char>(c);
  return (u >= 'A' && u <= 'Z') ? static_cast<unsigned char>(u - 'A' + 'a') : u;
}

}  // namespace

bool naturalLess(std::string_view a, std::string_view b) {
  // tie: the first secondary difference (-1: a first, +1: b first, 0: none
  // yet); it decides only when the primary comparison finds no difference.
  int tie = 0;
  std::size_t i = 0, j = 0;
  while (i < a.size() && j < b.size()) {
    if (isDigit(a[i]) && isDigit(b[j])) {
      std::size_t ie = i, je = j;
      while (ie < a.size() && isDigit(a[ie])) ++ie;
      while (je < b.size() && isDigit(b[je])) ++je;
      std::size_t ia = i, jb = j;  // skip leading zeros
      while (ia + 1 < ie && a[ia] == '0') ++ia;
      while (jb + 1 < je && b[jb] == '0') ++jb;
      const std::string_view na = a.substr(ia, ie - ia), nb = b.substr(jb, je - jb);
      if (na.size() != nb.size()) return na.size() < nb.size();
      if (na != nb) return na < nb;
      if (tie == 0 && ie - i != je - j) tie = (ie - i) < (je - j) ? -1 : 1;
      i = ie;
      j = je;
      continue;
    }
    const unsigned char ca = lower(a[i]), cb = lower(b[j]);
    if (ca != cb) return ca < cb;
    if (tie == 0 && a[i] != b[j])
      tie = static_cast<unsigned char>(a[i]) < static_cast<unsigned char>(b[j]) ? -1 : 1;
    ++i;
    ++j;
  }
  const bool aEnded = i == a.size(), bEnded = j == b.size();
  if (aEnded != bEnded) return aEnded;  // a prefix sorts first
  return tie < 0;
}

void naturalSort(std::vector<std::string>& names) {
  std::sort(names.begin(), names.end(),
            [](const std::string& x, const std::string& y) { return naturalLess(x, y); });
}

}  // namespace strand::io
