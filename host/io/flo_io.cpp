#include "strand/io/flo_io.hpp"

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <vector>

#include <opencv2/video/tracking.hpp>

#include "strand/error.hpp"
#include "strand/io/checked_file.hpp"
#include "strand/io/convert.hpp"

namespace strand::io {
namespace {

constexpr float kTag = 202021.25f;
// Sanity bound on each side: a larger header is a corrupt file, not a flow
// field (it would also overflow the size arithmetic on 32-bit hosts).
constexpr std::int64_t kMaxSide = 1 << 16;

std::uint32_t le32(const unsigned char* p) {
  return static_cast<std::uint32_t>(p[0]) | static_cast<std::uint32_t>(p[1]) << 8 |
         static_cast<std::uint32_t>(p[2]) << 16 | static_cast<std::uint32_t>(p[3]) << 24;
}

float leFloat(const unsigned char* p) {
  const std::uint32_t bits = le32(p);
  float f;
  std::memcpy(&f, &bits, sizeof f);
  return f;
}

}  // namespace

Image readFlo(const std::string& path) {
  require(std::filesystem::exists(path), ErrorCode::Io, path, "no such file");
  require(std::filesystem::is_regular_file(path), ErrorCode::Io, path, "not a regular file");
  std::ifstream in(path, std::ios::binary);
  require(static_cast<bool>(in), ErrorCode::Io, path, "cannot open .flo file");
  const std::vector<unsigned char> bytes((std::istreambuf_iterator<char>(in)),
                                         std::istreambuf_iterator<char>());
  require(!in.bad(), ErrorCode::Io, path, "read error");
  require(bytes.size() >= 12, ErrorCode::Io, path,
          "not a .flo file: " + std::to_string(bytes.size()) + " bytes is shorter than the 12-byte header");
  require(leFloat(bytes.data()) == kTag, ErrorCode::Io, path,
          "not a .flo file: the tag is not 202021.25 (corrupt file or another format)");
  const auto w = static_cast<std::int64_t>(static_cast<std::int32_t>(le32(bytes.data() + 4)));
  const auto h = static_cast<std::int64_t>(static_cast<std::int32_t>(le32(bytes.data() + 8)));
  require(w > 0 && h > 0 && w <= kMaxSide && h <= kMaxSide, ErrorCode::Io, path,
          "corrupt .flo header: size " + std::to_string(w) + "x" + std::to_string(h));
  const std::int64_t expected = 12 + w * h * 8;
  const auto have = static_cast<std::int64_t>(bytes.size());
  require(have >= expected, ErrorCode::Io, path,
          "truncated .flo file: a " + std::to_string(w) + "x" + std::to_string(h) + " field needs " +
              std::to_string(expected) + " bytes, the file has " + std::to_string(have));
  require(have == expected, ErrorCode::Io, path,
          "corrupt .flo file: " + std::to_string(have - expected) + " bytes after the " + std::to_string(w) +
              "x" + std::to_string(h) + " field");
  Image flow(static_cast<int>(w), static_cast<int>(h), 2);
  const unsigned char* p = bytes.data() + 12;
  float* dst = flow.data();
  for (std::int64_t i = 0; i < 2 * w * h; ++i) dst[i] = leFloat(p + 4 * i);
  return flow;
}

void writeFlo(const std::string& path, const Image& flow) {
  require(!flow.empty() && flow.channels() == 2, ErrorCode::InvalidImage, path,
          "a .flo file holds a 2-channel flow field, got " + std::to_string(flow.channels()) + " channel(s)");
  // Middlebury layout: "PIEH", width, height (int32), then u,v per pixel,
  // all little-endian. Built in memory and written with every step checked
  // (cv::writeOpticalFlow reports success on a full disk).
  std::vector<char> bytes(12 + flow.pixelCount() * 2 * sizeof(float));
  const float tag = 202021.25f;
  const std::int32_t w = flow.width(), h = flow.height();
  std::memcpy(bytes.data(), &tag, 4);
  std::memcpy(bytes.data() + 4, &w, 4);
  std::memcpy(bytes.data() + 8, &h, 4);
  char* p = bytes.data() + 12;
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      for (int c = 0; c < 2; ++c, p += sizeof(float)) {
        const float v = flow.at(x, y, c);
        std::memcpy(p, &v, sizeof(float));
      }
    }
  }
  writeFileChecked(path, bytes.data(), bytes.size());
}

}  // namespace strand::io
