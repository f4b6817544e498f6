#include "strand/io/float_tiff.hpp"

#include <tiffio.h>

#include <memory>

#include "strand/error.hpp"
#include "strand/io/atomic_file.hpp"
#include "strand/io/checked_file.hpp"

namespace strand::io {
namespace {

struct TiffCloser {
  void operator()(TIFF* t) const {
    if (t) TIFFClose(t);
  }
};
using TiffHandle = std::unique_ptr<TIFF, TiffCloser>;

// libtiff prints warnings and errors to stderr by default; the engine reports
// failures through its own errors instead.
void silenceLibtiff() {
  static const bool once = [] {
    TIFFSetWarningHandler(nullptr);
    TIFFSetErrorHandler(nullptr);
    return true;
  }();
  (void)once;
}

// Writes the whole TIFF at `file` (a temporary, see writeFloatTiffFile),
// closing it checked: libtiff writes the directory at close.
void writeFloatTiffTo(const std::string& file, const std::string& path, const Image& image) {
  TiffHandle t(TIFFOpen(file.c_str(), "w"));
  require(t != nullptr, ErrorCode::Io, path,
          "cannot open for writing (check the directory exists and is writable)");
  const auto spp = static_cast<std::uint16_t>(image.channels());
  bool ok = TIFFSetField(t.get(), TIFFTAG_IMAGEWIDTH, static_cast<std::uint32_t>(image.width())) &&
            TIFFSetField(t.get(), TIFFTAG_IMAGELENGTH, static_cast<std::uint32_t>(image.height())) &&
            TIFFSetField(t.get(), TIFFTAG_SAMPLESPERPIXEL, spp) &&
            TIFFSetField(t.get(), TIFFTAG_BITSPERSAMPLE, static_cast<std::uint16_t>(32)) &&
            TIFFSetField(t.get(), TIFFTAG_SAMPLEFORMAT, static_cast<std::uint16_t>(SAMPLEFORMAT_IEEEFP)) &&
            TIFFSetField(t.get(), TIFFTAG_PLANARCONFIG, static_cast<std::uint16_t>(PLANARCONFIG_CONTIG)) &&
            TIFFSetField(t.get(), TIFFTAG_PHOTOMETRIC, static_cast<std::uint16_t>(PHOTOMETRIC_MINISBLACK)) &&
            TIFFSetField(t.get(), TIFFTAG_COMPRESSION, static_cast<std::uint16_t>(COMPRESSION_NONE)) &&
            TIFFSetField(t.get(), TIFFTAG_ROWSPERSTRIP, TIFFDefaultStripSize(t.get(), 0));
  if (ok && spp == 2) {
    const std::uint16_t extra[1] = {EXTRASAMPLE_UNSPECIFIED};
    ok = TIFFSetField(t.get(), TIFFTAG_EXTRASAMPLES, static_cast<std::uint16_t>(1), extra);
  }
  require(ok, ErrorCode::Io, path, "cannot set the TIFF header fields");
  for (int y = 0; y < image.height(); ++y) {
    require(
        TIFFWriteScanline(t.get(), const_cast<float*>(image.row(y)), static_cast<std::uint32_t>(y), 0) == 1,
        ErrorCode::Io, path, "write failed at row " + std::to_string(y) + " (disk full?)");
  }
  require(TIFFFlush(t.get()) == 1, ErrorCode::Io, path, "flush failed (disk full?)");
}

}  // namespace

void writeFloatTiffFile(const std::string& path, const Image& image) {
  silenceLibtiff();
  require(!image.empty(), ErrorCode::InvalidImage, path, "nothing to write: image is empty");
  require(image.channels() == 1 || image.channels() == 2, ErrorCode::InvalidImage, path,
          "float TIFF output takes 1 or 2 channels, got " + std::to_string(image.channels()));
  writeFileAtomically(path, [&](const std::string& file) { writeFloatTiffTo(file, path, image); });
}

Image readFloatTiffFile(const std::string& path) {
  silenceLibtiff();
  // A regular file, within the pixel cap, and with its strips inside the
  // file: nothing is allocated from a header that lies.
  checkImageFile(path);
  TiffHandle t(TIFFOpen(path.c_str(), "r"));
  require(t != nullptr, ErrorCode::Io, path, "cannot open as TIFF (missing, unreadable or not a TIFF)");
  std::uint32_t w = 0, h = 0;
  std::uint16_t spp = 1, bps = 0, fmt = SAMPLEFORMAT_UINT, planar = PLANARCONFIG_CONTIG;
  require(TIFFGetField(t.get(), TIFFTAG_IMAGEWIDTH, &w) && TIFFGetField(t.get(), TIFFTAG_IMAGELENGTH, &h),
          ErrorCode::Io, path, "corrupt TIFF: no image size");
  TIFFGetFieldDefaulted(t.get(), TIFFTAG_SAMPLESPERPIXEL, &spp);
  TIFFGetFieldDefaulted(t.get(), TIFFTAG_BITSPERSAMPLE, &bps);
  TIFFGetFieldDefaulted(t.get(), TIFFTAG_SAMPLEFORMAT, &fmt);
  TIFFGetFieldDefaulted(t.get(), TIFFTAG_PLANARCONFIG, &planar);
  require(bps == 32 && fmt == SAMPLEFORMAT_IEEEFP, ErrorCode::Io, path, "not a 32-bit float TIFF");
  require(spp == 1 || spp == 2, ErrorCode::Io, path,
          "expected 1 or 2 samples per pixel, got " + std::to_string(spp));
  require(planar == PLANARCONFIG_CONTIG, ErrorCode::Io, path, "planar TIFF layouts are not supported");
  require(w > 0 && h > 0 && w < 65536 && h < 65536, ErrorCode::Io, path, "implausible image size");
  require(TIFFScanlineSize64(t.get()) == static_cast<tmsize_t>(w) * spp * 4, ErrorCode::Io, path,
          "unexpected scanline size");
  Image out(static_cast<int>(w), static_cast<int>(h), spp);
  for (std::uint32_t y = 0; y < h; ++y) {
    require(TIFFReadScanline(t.get(), out.row(static_cast<int>(y)), y, 0) == 1, ErrorCode::Io, path,
            "corrupt or truncated TIFF at row " + std::to_string(y));
  }
  return out;
}

}  // namespace strand::io
