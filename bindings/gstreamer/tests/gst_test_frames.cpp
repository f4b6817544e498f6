#include "gst_test_frames.hpp"

#include <cmath>
#include <cstring>
#include <stdexcept>

namespace strand::gst::test {

ImageView TestFrame::view() const {
  ImageView v;
  v.data = bytes.data();
  v.width = GST_VIDEO_INFO_WIDTH(&info);
  v.height = GST_VIDEO_INFO_HEIGHT(&info);
  v.strideBytes = static_cast<std::size_t>(GST_VIDEO_INFO_PLANE_STRIDE(&info, 0));
  switch (GST_VIDEO_INFO_FORMAT(&info)) {
    case GST_VIDEO_FORMAT_GRAY8:
      v.type = PixelType::U8, v.layout = PixelLayout::Grey;
      break;
    case GST_VIDEO_FORMAT_GRAY16_LE:
      v.type = PixelType::U16, v.layout = PixelLayout::Grey;
      break;
    case GST_VIDEO_FORMAT_BGRx:
    case GST_VIDEO_FORMAT_BGRA:
      v.type = PixelType::U8, v.layout = PixelLayout::BGRA;
      break;
    case GST_VIDEO_FORMAT_RGBx:
    case GST_VIDEO_FORMAT_RGBA:
      v.type = PixelType::U8, v.layout = PixelLayout::RGBA;
      break;
    case GST_VIDEO_FORMAT_BGR:
      v.type = PixelType::U8, v.layout = PixelLayout::BGR;
      break;
    case GST_VIDEO_FORMAT_RGB:
      v.type = PixelType::U8, v.layout = PixelLayout::RGB;
      break;
    default:
      throw std::invalid_argument("TestFrame: format not taken by the elements");
  }
  return v;
}

GstBuffer* TestFrame::buffer(int index) const {
  GstBuffer* b = gst_buffer_new_memdup(bytes.data(), bytes.size());
  GST_BUFFER_PTS(b) = GST_BUFFER_DTS(b) = static_cast<GstClockTime>(index) * kFrameDuration;
  GST_BUFFER_DURATION(b) = kFrameDuration;
  GST_BUFFER_OFFSET(b) = static_cast<guint64>(index);
  GST_BUFFER_OFFSET_END(b) = static_cast<guint64>(index + 1);
  return b;
}

TestFrame makeFrame(GstVideoFormat format, int width, int height, const GreyPattern& grey) {
  TestFrame f;
  gst_video_info_set_format(&f.info, format, static_cast<guint>(width), static_cast<guint>(height));
  f.bytes.assign(GST_VIDEO_INFO_SIZE(&f.info), 0);
  const int pixelBytes = GST_VIDEO_INFO_COMP_PSTRIDE(&f.info, 0);
  const bool sixteen = format == GST_VIDEO_FORMAT_GRAY16_LE;
  const bool alpha = format == GST_VIDEO_FORMAT_BGRA || format == GST_VIDEO_FORMAT_RGBA;
  const int colours = pixelBytes == 4 ? 3 : pixelBytes;
  for (int y = 0; y < height; ++y) {
    std::uint8_t* row =
        f.bytes.data() + static_cast<std::size_t>(y) * GST_VIDEO_INFO_PLANE_STRIDE(&f.info, 0);
    for (int x = 0; x < width; ++x) {
      const float g = grey(x, y);
      std::uint8_t* px = row + static_cast<std::size_t>(x) * pixelBytes;
      // 16-bit samples are 257 x the 8-bit ones: the same grey frame.
      const auto v8 = static_cast<std::uint8_t>(std::lround(g * 255.0f));
      if (sixteen) {
        const auto v = static_cast<std::uint16_t>(v8 * 257);
        px[0] = static_cast<std::uint8_t>(v & 0xff);
        px[1] = static_cast<std::uint8_t>(v >> 8);
        continue;
      }
      for (int c = 0; c < colours; ++c) px[c] = v8;
      if (pixelBytes == 4) px[3] = alpha ? 255 : 0;
    }
  }
  return f;
}

GreyPattern linePattern(bool bright) {
  return [bright](int x, int y) {
    // Distance to the line 0.4 x - y + 20 = 0.
    const float d =
        std::fabs(0.4f * static_cast<float>(x) - static_cast<float>(y) + 20.0f) / std::sqrt(1.16f);
    const float g = 0.1f + 0.8f * std::exp(-d * d / (2.0f * 1.5f * 1.5f));
    return bright ? g : 1.0f - g;
  };
}

GreyPattern texturePattern(float shift) {
  return [shift](int x, int y) {
    const float u = static_cast<float>(x) - shift, v = static_cast<float>(y);
    return 0.5f + 0.2f * std::sin(u * 0.35f) * std::cos(v * 0.27f) + 0.15f * std::sin((u + 0.6f * v) * 0.18f);
  };
}

std::string rawCaps(GstVideoFormat format, int width, int height) {
  return std::string("video/x-raw, format=") + gst_video_format_to_string(format) +
         ", width=" + std::to_string(width) + ", height=" + std::to_string(height) + ", framerate=30/1";
}

Image floatImageOf(GstBuffer* buffer, int width, int height, int channels) {
  Image out(width, height, channels);
  if (gst_buffer_get_size(buffer) != out.bytes()) throw std::runtime_error("float buffer of the wrong size");
  gst_buffer_extract(buffer, 0, out.data(), out.bytes());
  return out;
}

}  // namespace strand::gst::test
