// The raw video formats the elements take, how each maps to the engine's
// ImageView, and the float media type the elements put out (GStreamer 1.22
// has no float grey video/x-raw format: gst_video_format_from_string
// ("GRAY32F") is GST_VIDEO_FORMAT_UNKNOWN).
#pragma once

#include <gst/video/video.h>

#include <optional>

#include "strand/image.hpp"
#include "strand/image_view.hpp"

namespace strand::gst {

// The sink formats of strandfrangi and strandflow.
#define STRAND_GST_INPUT_FORMATS "{ GRAY8, GRAY16_LE, BGRx, RGBx, BGRA, RGBA, BGR, RGB }"

// video/x-strand-float: tightly packed little-endian float32 rows (the row
// stride is width * channels * 4). format=GRAY32F is one channel (Frangi
// V); format=UV32F is two interleaved channels (flow u right, v down, in
// pixels).
inline constexpr const char* kFloatMediaType = "video/x-strand-float";
inline constexpr const char* kGrey32F = "GRAY32F";
inline constexpr const char* kFlow32F = "UV32F";

struct SampleFormat {
  PixelType type = PixelType::U8;
  PixelLayout layout = PixelLayout::Grey;
};

// nullopt for a format the elements do not take.
std::optional<SampleFormat> sampleFormatOf(GstVideoFormat format);

// A view of plane 0 of a mapped frame, with its stride (from the frame's
// GstVideoMeta when it has one). The frame's format must be one of
// STRAND_GST_INPUT_FORMATS.
ImageView imageViewOf(const GstVideoFrame& frame);

// Caps of the float stream: media type, format, and the width, height and
// framerate fields copied from `like` when it has them.
GstCaps* floatCapsLike(const GstStructure* like, const char* format);
// video/x-raw in any of STRAND_GST_INPUT_FORMATS with `like`'s width,
// height and framerate.
GstCaps* rawCapsLike(const GstStructure* like);

// A new buffer of the float stream that takes the image over: its samples
// are the buffer's memory, no copy.
GstBuffer* floatBufferOf(Image image);

}  // namespace strand::gst
