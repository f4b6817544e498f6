#include "strand/io/image_header.hpp"

#include <tiffio.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cctype>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <memory>

#include "strand/error.hpp"

namespace strand::io {
namespace {

std::atomic<std::uint64_t> gMaxImagePixels{kDefaultMaxImagePixels};

std::uint64_t be16(const unsigned char* p) {
  return (std::uint64_t{p[0]} << 8) | p[1];
}
std::uint64_t be32(const unsigned char* p) {
  return (be16(p) << 16) | be16(p + 2);
}
std::uint64_t le16(const unsigned char* p) {
  return (std::uint64_t{p[1]} << 8) | p[0];
}
std::uint64_t le32(const unsigned char* p) {
  return (le16(p + 2) << 16) | le16(p);
}
std::uint64_t absInt32(std::uint64_t v) {
  const auto s = static_cast<std::int32_t>(static_cast<std::uint32_t>(v));
  return s < 0 ? static_cast<std::uint64_t>(-static_cast<std::int64_t>(s)) : static_cast<std::uint64_t>(s);
}

// JPEG: walk the marker segments to the first start-of-frame.
std::optional<ImageExtent> jpegExtent(std::ifstream& in) {
  in.seekg(2);
  for (int segments = 0; segments < 4096; ++segments) {
    int c = in.get();
    if (c != 0xFF) return std::nullopt;
    while (c == 0xFF) c = in.get();  // fill bytes
    if (c == EOF) return std::nullopt;
    if (c == 0x01 || (c >= 0xD0 && c <= 0xD8)) continue;  // no length
    if (c == 0xD9 || c == 0xDA) return std::nullopt;      // image end, scan start
    unsigned char len[2];
    if (!in.read(reinterpret_cast<char*>(len), 2)) return std::nullopt;
    const std::uint64_t n = be16(len);
    if (n < 2) return std::nullopt;
    const bool sof = c >= 0xC0 && c <= 0xCF && c != 0xC4 && c != 0xC8 && c != 0xCC;
    if (sof) {
      unsigned char f[5];
      if (n < 7 || !in.read(reinterpret_cast<char*>(f), 5)) return std::nullopt;
      return ImageExtent{be16(f + 3), be16(f + 1)};
    }
    in.seekg(static_cast<std::streamoff>(n - 2), std::ios::cur);
  }
  return std::nullopt;
}

// PNM (P1..P6): width and height are the first two numbers after the magic.
std::optional<ImageExtent> pnmExtent(std::ifstream& in) {
  in.seekg(2);
  std::uint64_t v[2] = {0, 0};
  for (std::uint64_t& x : v) {
    int c = in.get();
    while (c != EOF && (std::isspace(c) || c == '#')) {
      if (c == '#')
        while (c != EOF && c != '\n') c = in.get();
      c = in.get();
    }
    if (c == EOF || !std::isdigit(c)) return std::nullopt;
    for (int digits = 0; c != EOF && std::isdigit(c) && digits < 10; ++digits, c = in.get())
      x = x * 10 + static_cast<std::uint64_t>(c - '0');
  }
  return ImageExtent{v[0], v[1]};
}

std::uint64_t fileBytes(const std::string& path) {
  std::error_code ec;
  const std::uintmax_t size = std::filesystem::file_size(path, ec);
  require(!ec, ErrorCode::Io, path, "cannot read the file size: " + ec.message());
  return size;
}

// Throws Io when the first directory's strips (or tiles) lie outside the file
// or hold less than the image needs: a few hundred bytes may claim gigabytes.
void requireTiffDataWithinFile(TIFF* t, const std::string& path, std::uint32_t w, std::uint32_t h) {
  const std::uint64_t fileSize = fileBytes(path);
  std::uint16_t compression = COMPRESSION_NONE, planar = PLANARCONFIG_CONTIG, spp = 1;
  TIFFGetFieldDefaulted(t, TIFFTAG_COMPRESSION, &compression);
  TIFFGetFieldDefaulted(t, TIFFTAG_PLANARCONFIG, &planar);
  TIFFGetFieldDefaulted(t, TIFFTAG_SAMPLESPERPIXEL, &spp);
  const auto scanline = static_cast<std::uint64_t>(std::max<std::int64_t>(0, TIFFScanlineSize64(t)));
  const std::uint64_t bytes = scanline * h * (planar == PLANARCONFIG_SEPARATE ? spp : 1);
  const std::string declared = "the header declares " + std::to_string(w) + "x" + std::to_string(h) +
                               " pixels (" + std::to_string(bytes) + " bytes) in a file of " +
                               std::to_string(fileSize) + " bytes";
  // No codec libtiff ships expands more than about 1100:1 (deflate: 1032:1).
  const std::uint64_t ratio = compression == COMPRESSION_NONE ? 1 : 1100;
  require(bytes / ratio <= fileSize, ErrorCode::Io, path, "corrupt or truncated TIFF: " + declared);
  const bool tiled = TIFFIsTiled(t) != 0;
  const std::uint32_t chunks = tiled ? TIFFNumberOfTiles(t) : TIFFNumberOfStrips(t);
  std::uint64_t* offsets = nullptr;
  std::uint64_t* counts = nullptr;
  require(chunks > 0 && TIFFGetField(t, tiled ? TIFFTAG_TILEOFFSETS : TIFFTAG_STRIPOFFSETS, &offsets) &&
              offsets && TIFFGetField(t, tiled ? TIFFTAG_TILEBYTECOUNTS : TIFFTAG_STRIPBYTECOUNTS, &counts) &&
              counts,
          ErrorCode::Io, path, "corrupt TIFF: no strip offsets or byte counts");
  std::uint64_t total = 0;
  for (std::uint32_t i = 0; i < chunks; ++i) {
    require(offsets[i] <= fileSize && counts[i] <= fileSize - offsets[i], ErrorCode::Io, path,
            "truncated TIFF: " + std::string(tiled ? "tile " : "strip ") + std::to_string(i) +
                " lies past the end of the file");
    total += counts[i];
  }
  require(compression != COMPRESSION_NONE || tiled || total >= bytes, ErrorCode::Io, path,
          "truncated TIFF: " + declared + ", and its strips hold " + std::to_string(total));
}

std::optional<ImageExtent> tiffExtent(const std::string& path) {
  // Silenced here as in float_tiff.cpp: failures are reported by the decoder.
  TIFFSetWarningHandler(nullptr);
  TIFFSetErrorHandler(nullptr);
  struct Closer {
    void operator()(TIFF* t) const { TIFFClose(t); }
  };
  std::unique_ptr<TIFF, Closer> t(TIFFOpen(path.c_str(), "r"));  // reads the first directory only
  if (!t) return std::nullopt;
  std::uint32_t w = 0, h = 0;
  if (!TIFFGetField(t.get(), TIFFTAG_IMAGEWIDTH, &w) || !TIFFGetField(t.get(), TIFFTAG_IMAGELENGTH, &h))
    return std::nullopt;
  requireWithinPixelCap(w, h, path);
  requireTiffDataWithinFile(t.get(), path, w, h);
  return ImageExtent{w, h};
}

}  // namespace

void setMaxImagePixels(std::uint64_t pixels) {
  require(pixels > 0, ErrorCode::InvalidArgument, "--max-pixels", "must be at least 1");
  gMaxImagePixels.store(pixels);
}

std::uint64_t maxImagePixels() {
  return gMaxImagePixels.load();
}

std::optional<ImageExtent> readImageHeaderExtent(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::array<unsigned char, 32> h{};
  if (!in.read(reinterpret_cast<char*>(h.data()), 2)) return std::nullopt;
  in.read(reinterpret_cast<char*>(h.data()) + 2, h.size() - 2);
  const auto got = static_cast<std::size_t>(in.gcount()) + 2;
  in.clear();
  const unsigned char* p = h.data();
  static constexpr unsigned char kPng[8] = {0x89, 'P', 'N', 'G', 0x0D, 0x0A, 0x1A, 0x0A};
  if (got >= 24 && std::equal(kPng, kPng + 8, p) && std::equal(p + 12, p + 16, "IHDR"))
    return ImageExtent{be32(p + 16), be32(p + 20)};
  if (p[0] == 0xFF && p[1] == 0xD8) return jpegExtent(in);
  if (got >= 26 && p[0] == 'B' && p[1] == 'M') {
    if (le32(p + 14) == 12) return ImageExtent{le16(p + 18), le16(p + 20)};  // BITMAPCOREHEADER
    return ImageExtent{absInt32(le32(p + 18)), absInt32(le32(p + 22))};
  }
  if (p[0] == 'P' && p[1] >= '1' && p[1] <= '6') return pnmExtent(in);
  if ((p[0] == 'I' && p[1] == 'I') || (p[0] == 'M' && p[1] == 'M')) return tiffExtent(path);
  return std::nullopt;
}

void requireWithinPixelCap(std::uint64_t width, std::uint64_t height, const std::string& what) {
  const std::uint64_t cap = maxImagePixels();
  // Compared by division: a header's width * height can overflow 64 bits.
  const bool over = width != 0 && height > cap / width;
  // The message only when over: for a width of 0 (a header says so) its
  // UINT64_MAX / width divided by zero, SIGFPE (found by fuzzing, tests/fuzz).
  if (!over) return;
  throw Error(ErrorCode::InvalidImage, what,
              "image is " + std::to_string(width) + "x" + std::to_string(height) + " = " +
                  (height > UINT64_MAX / width ? std::string("over 2^64") : std::to_string(width * height)) +
                  " pixels, over the cap of " + std::to_string(cap) + " pixels (--max-pixels)");
}

}  // namespace strand::io
