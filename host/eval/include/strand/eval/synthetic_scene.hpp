// A generated stand-in for an endoscope frame: smooth tissue-like texture
// with dark suture threads (curved, one crossing itself) and a bright
// instrument edge. Used by `strand demo` and the benchmarks, so neither needs
// a download.
#pragma once

#include <cstdint>
#include <opencv2/core.hpp>

namespace strand::eval {

// 8-bit single-channel frame; the same seed gives the same frame.
cv::Mat makeSutureScene(int width, int height, std::uint32_t seed = 1);

}  // namespace strand::eval
