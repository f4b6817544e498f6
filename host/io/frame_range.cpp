#include "strand/io/frame_range.hpp"

#include <limits>

#include "strand/error.hpp"

namespace strand::io {

std::string FrameRange::describe() const {
  std::string s = "frames " + std::to_string(start) + "..";
  if (count) s += std::to_string(lastIndex());
  return s + " step " + std::to_string(step);
}

void validateRange(const FrameRange& range) {
  require(range.start >= 0, ErrorCode::InvalidArgument, "start",
          "the first frame must be >= 0, got " + std::to_string(range.start));
  require(range.step >= 1, ErrorCode::InvalidArgument, "step",
          "the step must be >= 1, got " + std::to_string(range.step));
  if (range.count) {
    require(
        *range.count >= 1, ErrorCode::InvalidArgument, "count",
        "the frame count must be >= 1 (leave it unset for all frames), got " + std::to_string(*range.count));
    const long long last =
        static_cast<long long>(range.start) + static_cast<long long>(*range.count - 1) * range.step;
    require(last <= std::numeric_limits<int>::max(), ErrorCode::InvalidArgument, "count",
            "start + (count - 1) * step does not fit in a frame index");
  }
}

}  // namespace strand::io
