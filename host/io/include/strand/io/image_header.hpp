// The pixel cap (docs/reliability.md): an image's width and height read from
// its header, so a small file that declares a huge image is refused before a
// decoder allocates for it.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

namespace strand::io {

// 2^28 pixels (16384 x 16384): far above any camera frame, far below what
// makes a decode or the engine's buffers exhaust memory.
constexpr std::uint64_t kDefaultMaxImagePixels = std::uint64_t{1} << 28;

// The process-wide cap (`--max-pixels`); readGrey, the image sequences and
// the float TIFF reader check it.
void setMaxImagePixels(std::uint64_t pixels);
std::uint64_t maxImagePixels();

struct ImageExtent {
  std::uint64_t width = 0, height = 0;
};

// The size a PNG (IHDR), JPEG (SOFn), BMP, PNM or TIFF (first directory)
// header declares; nullopt for other formats or a header too broken to say.
// A TIFF is checked here too, since libtiff allocates from its tags: the
// pixel cap, and strips (or tiles) that lie within the file and, when
// uncompressed, hold the whole image. Throws Io (InvalidImage for the cap)
// naming the path when not.
std::optional<ImageExtent> readImageHeaderExtent(const std::string& path);

// Throws InvalidImage naming `what`, the size and the cap when
// width * height is over maxImagePixels().
void requireWithinPixelCap(std::uint64_t width, std::uint64_t height, const std::string& what);

}  // namespace strand::io
