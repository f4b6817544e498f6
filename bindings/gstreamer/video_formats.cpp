#include "video_formats.hpp"

#include <memory>
#include <utility>

#include "strand/error.hpp"

namespace strand::gst {

std::optional<SampleFormat> sampleFormatOf(GstVideoFormat format) {
  switch (format) {
    case GST_VIDEO_FORMAT_GRAY8:
      return SampleFormat{PixelType::U8, PixelLayout::Grey};
    case GST_VIDEO_FORMAT_GRAY16_LE:
      return SampleFormat{PixelType::U16, PixelLayout::Grey};
    case GST_VIDEO_FORMAT_BGRx:
    case GST_VIDEO_FORMAT_BGRA:
      return SampleFormat{PixelType::U8, PixelLayout::BGRA};
    case GST_VIDEO_FORMAT_RGBx:
    case GST_VIDEO_FORMAT_RGBA:
      return SampleFormat{PixelType::U8, PixelLayout::RGBA};
    case GST_VIDEO_FORMAT_BGR:
      return SampleFormat{PixelType::U8, PixelLayout::BGR};
    case GST_VIDEO_FORMAT_RGB:
      return SampleFormat{PixelType::U8, PixelLayout::RGB};
    default:
      return std::nullopt;
  }
}

ImageView imageViewOf(const GstVideoFrame& frame) {
  const auto format = sampleFormatOf(GST_VIDEO_FRAME_FORMAT(&frame));
  require(format.has_value(), ErrorCode::InvalidImage, "video frame",
          std::string("unsupported format ") + gst_video_format_to_string(GST_VIDEO_FRAME_FORMAT(&frame)));
  ImageView view;
  view.data = GST_VIDEO_FRAME_PLANE_DATA(&frame, 0);
  view.width = GST_VIDEO_FRAME_WIDTH(&frame);
  view.height = GST_VIDEO_FRAME_HEIGHT(&frame);
  view.type = format->type;
  view.layout = format->layout;
  view.strideBytes = static_cast<std::size_t>(GST_VIDEO_FRAME_PLANE_STRIDE(&frame, 0));
  return view;
}

namespace {

GstCaps* withSizeOf(GstStructure* s, const GstStructure* like) {
  for (const char* field : {"width", "height", "framerate"}) {
    if (const GValue* v = gst_structure_get_value(like, field)) gst_structure_set_value(s, field, v);
  }
  return gst_caps_new_full(s, nullptr);
}

}  // namespace

GstCaps* floatCapsLike(const GstStructure* like, const char* format) {
  return withSizeOf(gst_structure_new(kFloatMediaType, "format", G_TYPE_STRING, format, nullptr), like);
}

GstCaps* rawCapsLike(const GstStructure* like) {
  GstCaps* formats = gst_caps_from_string("video/x-raw, format=(string)" STRAND_GST_INPUT_FORMATS);
  GstStructure* s = gst_structure_copy(gst_caps_get_structure(formats, 0));
  gst_caps_unref(formats);
  return withSizeOf(s, like);
}

GstBuffer* floatBufferOf(Image image) {
  auto owned = std::make_unique<Image>(std::move(image));
  const std::size_t bytes = owned->bytes();
  GstBuffer* out =
      gst_buffer_new_wrapped_full(static_cast<GstMemoryFlags>(0), owned->data(), bytes, 0, bytes, owned.get(),
                                  [](gpointer p) { std::unique_ptr<Image>(static_cast<Image*>(p)).reset(); });
  require(out != nullptr, ErrorCode::DeviceFailure, "float stream", "could not wrap an output buffer");
  owned.release();  // the buffer's memory owns it now
  return out;
}

}  // namespace strand::gst
