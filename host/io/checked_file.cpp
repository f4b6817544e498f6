#include "strand/io/checked_file.hpp"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "strand/error.hpp"
#include "strand/io/atomic_file.hpp"
#include "strand/io/image_header.hpp"

namespace strand::io {

void requireRegularFile(const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (ec && ec != std::errc::no_such_file_or_directory)
    throw Error(ErrorCode::Io, path, "cannot access: " + ec.message());
  require(fs::exists(st), ErrorCode::Io, path, "no such file");
  require(!fs::is_directory(st), ErrorCode::Io, path, "is a directory, not a file");
  require(fs::is_regular_file(st), ErrorCode::Io, path,
          "not a regular file (a device, FIFO or socket is not read)");
}

int nestingDepth(const std::string& text) {
  const auto first = text.find_first_not_of(" \t\r\n");
  const bool xml = first != std::string::npos && text[first] == '<';
  int depth = 0, deepest = 0;
  const std::size_t n = text.size();
  if (xml) {
    for (std::size_t i = 0; i < n; ++i) {
      if (text.compare(i, 4, "<!--") == 0) {
        const auto end = text.find("-->", i + 4);
        if (end == std::string::npos) break;
        i = end + 2;
      } else if (text[i] == '<' && i + 1 < n) {
        const char c = text[i + 1];
        if (c == '/') {
          depth = std::max(0, depth - 1);
        } else if (c != '?' && c != '!') {
          const auto close = text.find('>', i);
          const bool selfClosing = close != std::string::npos && close > i && text[close - 1] == '/';
          if (!selfClosing) deepest = std::max(deepest, ++depth);
        }
      }
    }
    return deepest;
  }
  // YAML or JSON: flow collections by brackets; block collections by the
  // indentation of a line plus its leading "- " entries (one column at least
  // per level), so a line's column bounds its depth.
  bool lineStart = true;
  int column = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const char c = text[i];
    if (c == '\n') {
      lineStart = true;
      column = 0;
      continue;
    }
    if (lineStart) {
      if (c == ' ' || c == '-' || c == '\t') {
        ++column;
        deepest = std::max(deepest, column / 2);
        continue;
      }
      lineStart = false;
    }
    if (c == '"' || c == '\'') {
      for (++i; i < n && text[i] != c && text[i] != '\n'; ++i)
        if (text[i] == '\\' && c == '"') ++i;
    } else if (c == '#') {
      while (i + 1 < n && text[i + 1] != '\n') ++i;
    } else if (c == '[' || c == '{') {
      deepest = std::max(deepest, ++depth);
    } else if (c == ']' || c == '}') {
      depth = std::max(0, depth - 1);
    }
  }
  return deepest;
}

std::optional<IntegerOutOfRange> findIntegerOutOfRange(const std::string& text) {
  const auto word = [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '.';
  };
  const std::size_t n = text.size();
  int line = 1;
  for (std::size_t i = 0; i < n; ++i) {
    const char c = text[i];
    if (c == '\n') {
      ++line;
    } else if (c == '"') {
      for (++i; i < n && text[i] != '"' && text[i] != '\n'; ++i)
        if (text[i] == '\\') ++i;
      if (i < n && text[i] == '\n') ++line;
    } else if (c == '#') {
      while (i + 1 < n && text[i + 1] != '\n') ++i;
    } else if (std::isdigit(static_cast<unsigned char>(c)) && (i == 0 || !word(text[i - 1]))) {
      std::size_t end = i;
      while (end < n && std::isdigit(static_cast<unsigned char>(text[end]))) ++end;
      const bool integer = end == n || !word(text[end]);
      const bool negative = i > 0 && text[i - 1] == '-';
      if (integer) {
        // Leading zeros do not count; more than 10 digits never fit.
        std::size_t first = i;
        while (first + 1 < end && text[first] == '0') ++first;
        const std::string digits = text.substr(first, end - first);
        const std::string limit = negative ? "2147483648" : "2147483647";
        if (digits.size() > limit.size() || (digits.size() == limit.size() && digits > limit))
          return IntegerOutOfRange{line, (negative ? "-" : "") + text.substr(i, end - i)};
      }
      i = end - 1;
    }
  }
  return std::nullopt;
}

void checkImageFile(const std::string& path) {
  requireRegularFile(path);
  // The pixel cap, from the header, before any decoder allocates.
  if (const auto extent = readImageHeaderExtent(path))
    requireWithinPixelCap(extent->width, extent->height, path);
  std::ifstream in(path, std::ios::binary);
  require(in.good(), ErrorCode::Io, path, std::string("cannot open: ") + std::strerror(errno));
  unsigned char magic[3] = {0, 0, 0};
  in.read(reinterpret_cast<char*>(magic), 3);
  if (in.gcount() < 3 || magic[0] != 0xFF || magic[1] != 0xD8 || magic[2] != 0xFF) return;
  // A JPEG ends with the EOI marker FF D9; libjpeg only warns on a truncated
  // file and pads it with grey. Entropy-coded data never holds FF D9, so the
  // marker in the last bytes (some writers pad after it) means complete.
  std::error_code ec;
  const std::uintmax_t size = std::filesystem::file_size(path, ec);
  require(!ec, ErrorCode::Io, path, "cannot read the file size: " + ec.message());
  const std::uintmax_t tail = std::min<std::uintmax_t>(size, 4096);
  std::string end(static_cast<std::size_t>(tail), '\0');
  in.seekg(static_cast<std::streamoff>(size - tail));
  in.read(end.data(), static_cast<std::streamsize>(tail));
  require(in.gcount() == static_cast<std::streamsize>(tail), ErrorCode::Io, path, "read failed");
  require(end.find("\xFF\xD9") != std::string::npos, ErrorCode::Io, path,
          "truncated JPEG (no end-of-image marker FF D9)");
}

std::string readTextFile(const std::string& path, const std::string& what) {
  requireRegularFile(path);
  std::error_code ec;
  const std::uintmax_t size = std::filesystem::file_size(path, ec);
  require(!ec, ErrorCode::Io, path, "cannot read the file size: " + ec.message());
  require(size <= kMaxTextFileBytes, ErrorCode::Io, path,
          "file is " + std::to_string(size) + " bytes, over the " + std::to_string(kMaxTextFileBytes) +
              "-byte limit for " + what);
  std::ifstream in(path, std::ios::binary);
  require(in.good(), ErrorCode::Io, path, std::string("cannot open: ") + std::strerror(errno));
  std::string text;
  text.reserve(static_cast<std::size_t>(size));
  // Read at most one byte past the cap: the file may grow after the check.
  char buf[65536];
  while (in.read(buf, sizeof buf) || in.gcount() > 0) {
    text.append(buf, static_cast<std::size_t>(in.gcount()));
    require(text.size() <= kMaxTextFileBytes, ErrorCode::Io, path,
            "grew past the " + std::to_string(kMaxTextFileBytes) + "-byte limit for " + what + " while read");
  }
  require(!in.bad(), ErrorCode::Io, path, "read failed");
  return text;
}

cv::FileStorage openFileStorageForReading(const std::string& path) {
  const std::string text = readTextFile(path, "calibration files");
  require(!text.empty(), ErrorCode::Io, path, "file is empty");
  // OpenCV's XML parser dereferences a null pointer on a NUL byte inside
  // the text (SIGSEGV; found by fuzzing, tests/fuzz): text files hold none.
  if (const std::size_t nul = text.find('\0'); nul != std::string::npos) {
    throw Error(ErrorCode::Io, path,
                "NUL byte at offset " + std::to_string(nul) + " (not a text calibration file)");
  }
  const int depth = nestingDepth(text);
  require(depth <= kMaxNestingDepth, ErrorCode::InvalidArgument, path,
          "nesting is " + std::to_string(depth) + " levels deep, over the limit of " +
              std::to_string(kMaxNestingDepth) + " (not a calibration file)");
  // OpenCV's parser reads integers into an int and wraps the rest silently
  // (image_width: 99999999999 became 1215752191).
  if (const auto big = findIntegerOutOfRange(text))
    throw Error(ErrorCode::InvalidArgument, path,
                "line " + std::to_string(big->line) + ": the integer " + big->text +
                    " does not fit in 32 bits (OpenCV would wrap it)");
  cv::FileStorage fs;
  try {
    // Parse the bytes already checked, not the path again (it could change).
    fs.open(text, cv::FileStorage::READ | cv::FileStorage::MEMORY | cv::FileStorage::FORMAT_AUTO);
  } catch (const cv::Exception& e) {
    throw Error(
        ErrorCode::Io, path,
        std::string("malformed calibration file (not OpenCV FileStorage YAML; parser says '") + e.err + "')");
  } catch (const std::exception& e) {
    throw Error(ErrorCode::Io, path, std::string("malformed calibration file: ") + e.what());
  }
  require(fs.isOpened(), ErrorCode::Io, path, "cannot open as OpenCV FileStorage (YAML/XML/JSON)");
  return fs;
}

void writeFileChecked(const std::string& path, const void* bytes, std::size_t size) {
  writeFileAtomically(path, bytes, size);
}

void writeFileChecked(const std::string& path, const std::string& text) {
  writeFileChecked(path, text.data(), text.size());
}

cv::FileStorage openFileStorageForWriting(const std::string& path) {
  cv::FileStorage fs;
  try {
    // The format follows the extension, as FileStorage does for a path.
    const std::string ext = std::filesystem::path(path).extension().string();
    const int format = ext == ".xml"    ? cv::FileStorage::FORMAT_XML
                       : ext == ".json" ? cv::FileStorage::FORMAT_JSON
                                        : cv::FileStorage::FORMAT_YAML;
    fs.open(path, cv::FileStorage::WRITE | cv::FileStorage::MEMORY | format);
  } catch (const cv::Exception& e) {
    throw Error(ErrorCode::Io, path, std::string("cannot write: ") + e.err);
  }
  require(fs.isOpened(), ErrorCode::Io, path, "cannot start writing");
  return fs;
}

void commitFileStorage(const std::string& path, cv::FileStorage& fs) {
  std::string text;
  try {
    text = fs.releaseAndGetString();
  } catch (const cv::Exception& e) {
    throw Error(ErrorCode::Io, path, std::string("cannot write: ") + e.err);
  }
  writeFileChecked(path, text);
}

}  // namespace strand::io
