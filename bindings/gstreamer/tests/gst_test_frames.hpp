// Frames for the plugin tests: a grey pattern written in any of the
// elements' input formats (colour channels equal, so every format carries
// the same grey frame), and the elements' float outputs read back.
#pragma once

#include <gst/gst.h>
#include <gst/video/video.h>

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "strand/image.hpp"
#include "strand/image_view.hpp"

namespace strand::gst::test {

constexpr GstClockTime kFrameDuration = GST_SECOND / 30;  // the tests' 30/1 caps

using GreyPattern = std::function<float(int x, int y)>;  // values in [0, 1]

struct TestFrame {
  GstVideoInfo info{};
  std::vector<std::uint8_t> bytes;  // rows at info's stride
  ImageView view() const;
  // A new buffer with these bytes; PTS = DTS = index frames, duration one
  // frame, offset index.
  GstBuffer* buffer(int index) const;
};

TestFrame makeFrame(GstVideoFormat format, int width, int height, const GreyPattern& grey);

// A ridge 0.8 high (sigma 1.5 px across) along y = 0.4 x + 20 on 0.1, or
// its negative (a dark ridge on 0.9).
GreyPattern linePattern(bool bright);
// A smooth texture moved `shift` pixels to the right.
GreyPattern texturePattern(float shift);

// "video/x-raw, format=F, width=W, height=H, framerate=30/1".
std::string rawCaps(GstVideoFormat format, int width, int height);

// The float stream's samples as an engine image (channels 1 or 2).
Image floatImageOf(GstBuffer* buffer, int width, int height, int channels);

}  // namespace strand::gst::test
