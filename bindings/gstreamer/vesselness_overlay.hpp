// strandfrangi's output=overlay picture: the response drawn over the input
// frame in the input's own format. Colour formats are tinted red, grey
// formats brightened towards white, each pixel by a = V / max V of the frame
// (so a frame without ridges stays as it was).
#pragma once

#include <gst/video/video.h>

#include "strand/image.hpp"

namespace strand::gst {

// in and out: mapped frames of the same format and size (one of
// STRAND_GST_INPUT_FORMATS); response: 1 channel of that size.
void drawVesselnessOverlay(const Image& response, const GstVideoFrame& in, GstVideoFrame& out);

// A new buffer of `info`'s format holding the overlay over `input`.
GstBuffer* vesselnessOverlayBuffer(const Image& response, const GstVideoInfo& info, GstBuffer* input);

}  // namespace strand::gst
