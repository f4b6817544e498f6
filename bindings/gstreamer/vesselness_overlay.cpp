#include "vesselness_overlay.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>

#include "mapped_frame.hpp"
#include "strand/error.hpp"
#include "video_formats.hpp"

namespace strand::gst {
namespace {

float weightScale(const Image& response) {
  float maxV = 0.0f;
  for (int y = 0; y < response.height(); ++y)
    for (int x = 0; x < response.width(); ++x) maxV = std::max(maxV, response.at(x, y));
  return maxV > 0.0f && std::isfinite(maxV) ? 1.0f / maxV : 0.0f;
}

template <typename T>
T towards(T value, float target, float a) {
  return static_cast<T>(std::lround(static_cast<float>(value) + (target - static_cast<float>(value)) * a));
}

}  // namespace

void drawVesselnessOverlay(const Image& response, const GstVideoFrame& in, GstVideoFrame& out) {
  const GstVideoFormat format = GST_VIDEO_FRAME_FORMAT(&in);
  const auto sample = sampleFormatOf(format);
  const int width = GST_VIDEO_FRAME_WIDTH(&in), height = GST_VIDEO_FRAME_HEIGHT(&in);
  require(sample.has_value() && format == GST_VIDEO_FRAME_FORMAT(&out) && width == response.width() &&
              height == response.height() && width == GST_VIDEO_FRAME_WIDTH(&out) &&
              height == GST_VIDEO_FRAME_HEIGHT(&out),
          ErrorCode::Internal, "overlay", "input, output and response frames differ");
  const float scale = weightScale(response);
  const int channels = channelsOf(sample->layout);
  // Where red sits in the pixel, for the colour layouts.
  const int red = (sample->layout == PixelLayout::BGR || sample->layout == PixelLayout::BGRA) ? 2 : 0;
  const auto* src = static_cast<const std::uint8_t*>(GST_VIDEO_FRAME_PLANE_DATA(&in, 0));
  auto* dst = static_cast<std::uint8_t*>(GST_VIDEO_FRAME_PLANE_DATA(&out, 0));
  const std::size_t srcStride = GST_VIDEO_FRAME_PLANE_STRIDE(&in, 0);
  const std::size_t dstStride = GST_VIDEO_FRAME_PLANE_STRIDE(&out, 0);
  for (int y = 0; y < height; ++y) {
    const std::uint8_t* s = src + y * srcStride;
    std::uint8_t* d = dst + y * dstStride;
    for (int x = 0; x < width; ++x) {
      const float a = std::clamp(response.at(x, y) * scale, 0.0f, 1.0f);
      if (sample->type == PixelType::U16) {
        std::uint16_t v;
        std::memcpy(&v, s + 2 * x, 2);
        v = towards<std::uint16_t>(v, 65535.0f, a);
        std::memcpy(d + 2 * x, &v, 2);
      } else if (sample->layout == PixelLayout::Grey) {
        d[x] = towards<std::uint8_t>(s[x], 255.0f, a);
      } else {
        const std::uint8_t* sp = s + channels * x;
        std::uint8_t* dp = d + channels * x;
        for (int c = 0; c < channels; ++c) {
          if (c == 3)
            dp[c] = sp[c];  // alpha or padding as it was
          else
            dp[c] = towards<std::uint8_t>(sp[c], c == red ? 255.0f : 0.0f, a);
        }
      }
    }
  }
}

GstBuffer* vesselnessOverlayBuffer(const Image& response, const GstVideoInfo& info, GstBuffer* input) {
  require(input != nullptr, ErrorCode::Internal, "overlay", "the input frame was not kept");
  GstBuffer* out = gst_buffer_new_allocate(nullptr, GST_VIDEO_INFO_SIZE(&info), nullptr);
  require(out != nullptr, ErrorCode::DeviceFailure, "overlay", "could not allocate an output buffer");
  try {
    MappedFrame in(info, input, GST_MAP_READ, "overlay input");
    MappedFrame picture(info, out, GST_MAP_WRITE, "overlay output");
    drawVesselnessOverlay(response, in.frame(), picture.frame());
  } catch (...) {
    gst_buffer_unref(out);
    throw;
  }
  return out;
}

}  // namespace strand::gst
