// Checks made before a file is handed to a library that would crash, hang or
// allocate without bound on a hostile one (docs/reliability.md): regular files
// only, a size cap and a nesting limit for text files, and writes whose every
// byte is checked.
#pragma once

#include <cstddef>
#include <cstdint>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

namespace strand::io {

// Text inputs (calibration YAML/XML/JSON) larger than this are refused.
constexpr std::uintmax_t kMaxTextFileBytes = 16u << 20;
// Deeper nesting is refused before OpenCV's recursive FileStorage parser runs.
constexpr int kMaxNestingDepth = 64;

// Throws Io naming `path` unless it is an existing regular file (or a
// symlink to one): a directory, a device (/dev/null, /dev/zero) or a FIFO
// would fail late, read forever or block.
void requireRegularFile(const std::string& path);

// requireRegularFile, the pixel cap from the header (image_header.hpp), and
// for a JPEG (FF D8 FF) the end-of-image marker: a truncated JPEG is an Io
// error, not a grey-padded image.
void checkImageFile(const std::string& path);

// The whole of a text input (CSV, JSON Lines, calibration files) after
// requireRegularFile and the kMaxTextFileBytes cap; `what` names the kind
// in the refusal ("the points CSV"). Throws Io naming the path.
std::string readTextFile(const std::string& path, const std::string& what);

// The deepest nesting of brackets, braces, XML elements or YAML block
// indentation in `text` (quoted strings and comments skipped).
int nestingDepth(const std::string& text);

// The first integer literal in `text` (a digit run bounded by neither a
// letter, a digit, '_' nor '.'; quoted strings and # comments skipped) that
// does not fit in a 32-bit int, with its line; OpenCV's parser would wrap it.
struct IntegerOutOfRange {
  int line = 0;
  std::string text;
};
std::optional<IntegerOutOfRange> findIntegerOutOfRange(const std::string& text);

// Opens a FileStorage (YAML/XML/JSON) for reading after the checks above, the
// size cap, the nesting limit and no integer that OpenCV would wrap. Throws
// Io (or InvalidArgument for nesting and integers) naming the file.
cv::FileStorage openFileStorageForReading(const std::string& path);

// Writes `bytes` to `path` through writeFileAtomically (atomic_file.hpp):
// a temporary checked to the last byte, synced, then renamed over the path.
// Throws Io naming the path.
void writeFileChecked(const std::string& path, const void* bytes, std::size_t size);
void writeFileChecked(const std::string& path, const std::string& text);

// A FileStorage writing YAML to memory; commitFileStorage() writes it out
// with writeFileChecked.
cv::FileStorage openFileStorageForWriting(const std::string& path);
void commitFileStorage(const std::string& path, cv::FileStorage& fs);

}  // namespace strand::io
