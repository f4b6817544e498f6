// Natural order for file names, so that an image sequence plays in the order
// a person numbered it: digit runs compare as numbers ("2.png" before
// "10.png", which plain string order puts first), letters compare without
// regard to case.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace strand::io {

// A strict total order on strings. Digit runs compare by value, of any
// length (no integer overflow); other bytes compare ASCII case-insensitively.
// Strings that are equal under those rules ("img01" and "img1", "A" and "a")
// are ordered by the first place they differ: fewer leading zeros first,
// then plain byte order, so that sorting is deterministic.
bool naturalLess(std::string_view a, std::string_view b);

// Sorts names in place by naturalLess.
void naturalSort(std::vector<std::string>& names);

}  // namespace strand::io
