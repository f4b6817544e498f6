// A generated stand-in for an endoscope frame: smooth tissue-like texture
// with dark suture threads (curved, one crossing itself) and a bright
// instrument edge. Used by `strand demo` and the benchmarks, so neither needs
// a download.
#pragma once

#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

namespace strand::eval {

// 8-bit single-channel frame; the same seed gives the same frame.
cv::Mat makeSutureScene(int width, int height, std::uint32_t seed = 1);

// A short endoscope-like clip of that scene: the camera pans across a wider
// rendering by panPixels per frame, so the threads move through the frame.
std::vector<cv::Mat> makeSutureVideo(int width, int height, int frames, int panPixels = 2,
                                     std::uint32_t seed = 1);

}  // namespace strand::eval
