// Which frames of a source to deliver: from frame `start`, every `step`-th,
// `count` of them (or to the end of the source). Indices are the source's
// own frame numbers (0-based), so a result names the frame a person finds
// at that position in the video or the sequence.
#pragma once

#include <optional>
#include <string>

namespace strand::io {

struct FrameRange {
  int start = 0;             // first source frame index, >= 0
  std::optional<int> count;  // frames to deliver, >= 1; unset: to the end of the source
  int step = 1;              // take every step-th frame, >= 1

  // Source index of the k-th delivered frame (k = 0, 1, ...).
  int indexOf(int k) const { return start + k * step; }
  // Source index of the last frame of a bounded range.
  int lastIndex() const { return indexOf(count.value_or(1) - 1); }
  // "frames 2..8 step 3", "frames 5.. step 1", for messages.
  std::string describe() const;
};

// Throws InvalidArgument naming start, count or step when out of range, or
// when the last index does not fit in an int.
void validateRange(const FrameRange& range);

}  // namespace strand::io
