#include "strand/image_view.hpp"

#include <cmath>
#include <cstring>

#include "strand/error.hpp"

namespace strand {

const char* toString(PixelType type) {
  switch (type) {
    case PixelType::U8:
      return "u8";
    case PixelType::U16:
      return "u16";
    case PixelType::F32:
      return "f32";
  }
  return "?";
}

const char* toString(PixelLayout layout) {
  switch (layout) {
    case PixelLayout::Grey:
      return "grey";
    case PixelLayout::BGR:
      return "bgr";
    case PixelLayout::RGB:
      return "rgb";
    case PixelLayout::BGRA:
      return "bgra";
    case PixelLayout::RGBA:
      return "rgba";
  }
  return "?";
}

std::size_t bytesPerSample(PixelType type) {
  switch (type) {
    case PixelType::U8:
      return 1;
    case PixelType::U16:
      return 2;
    case PixelType::F32:
      return 4;
  }
  throw Error(ErrorCode::InvalidArgument, "image view",
              "unknown pixel type " + std::to_string(static_cast<int>(type)));
}

int channelsOf(PixelLayout layout) {
  switch (layout) {
    case PixelLayout::Grey:
      return 1;
    case PixelLayout::BGR:
    case PixelLayout::RGB:
      return 3;
    case PixelLayout::BGRA:
    case PixelLayout::RGBA:
      return 4;
  }
  throw Error(ErrorCode::InvalidArgument, "image view",
              "unknown pixel layout " + std::to_string(static_cast<int>(layout)));
}

void validateImageView(const ImageView& view, const std::string& what) {
  // bytesPerSample / channelsOf throw for values outside the enums (a C or
  // Python caller can pass any integer).
  const std::size_t sample = bytesPerSample(view.type);
  channelsOf(view.layout);
  require(view.data != nullptr, ErrorCode::InvalidImage, what, "data pointer is null");
  require(view.width > 0 && view.height > 0, ErrorCode::InvalidImage, what,
          "size must be positive, got " + std::to_string(view.width) + "x" + std::to_string(view.height));
  require(view.stride() >= view.rowBytes(), ErrorCode::InvalidImage, what,
          "row stride " + std::to_string(view.stride()) + " bytes is shorter than a row (" +
              std::to_string(view.rowBytes()) + " bytes)");
  require(view.stride() % sample == 0, ErrorCode::InvalidImage, what,
          "row stride " + std::to_string(view.stride()) + " bytes is not a multiple of the " +
              std::to_string(sample) + "-byte sample");
}

namespace {

template <typename T>
float sampleAt(const unsigned char* row, int index) {
  T v;
  std::memcpy(&v, row + static_cast<std::size_t>(index) * sizeof(T), sizeof(T));
  return static_cast<float>(v);
}

float readSample(const unsigned char* row, int index, PixelType type) {
  switch (type) {
    case PixelType::U8:
      return sampleAt<std::uint8_t>(row, index) * (1.0f / 255.0f);
    case PixelType::U16:
      return sampleAt<std::uint16_t>(row, index) * (1.0f / 65535.0f);
    case PixelType::F32:
      return sampleAt<float>(row, index);
  }
  return 0.0f;
}

}  // namespace

Image toGreyImage(const ImageView& view, const std::string& what) {
  validateImageView(view, what);
  const int ch = channelsOf(view.layout);
  // Offsets of R, G, B within a pixel.
  const bool bgr = view.layout == PixelLayout::BGR || view.layout == PixelLayout::BGRA;
  const int r = bgr ? 2 : 0;
  const int b = bgr ? 0 : 2;
  Image out(view.width, view.height, 1);
  const auto* base = static_cast<const unsigned char*>(view.data);
  for (int y = 0; y < view.height; ++y) {
    const unsigned char* row = base + static_cast<std::size_t>(y) * view.stride();
    float* dst = out.row(y);
    for (int x = 0; x < view.width; ++x) {
      float v;
      if (ch == 1) {
        v = readSample(row, x, view.type);
      } else {
        const int p = x * ch;
        v = 0.299f * readSample(row, p + r, view.type) + 0.587f * readSample(row, p + 1, view.type) +
            0.114f * readSample(row, p + b, view.type);
      }
      if (!std::isfinite(v)) {
        throw Error(ErrorCode::InvalidImage, what,
                    "non-finite value at pixel (" + std::to_string(x) + ", " + std::to_string(y) + ")");
      }
      dst[x] = v;
    }
  }
  return out;
}

ImageView viewOf(const Image& image) {
  require(!image.empty() && image.channels() == 1, ErrorCode::InvalidImage, "image view",
          "viewOf takes a non-empty 1-channel image");
  ImageView v;
  v.data = image.data();
  v.width = image.width();
  v.height = image.height();
  v.type = PixelType::F32;
  v.layout = PixelLayout::Grey;
  return v;
}

}  // namespace strand
