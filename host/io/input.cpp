#include "strand/io/input.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <filesystem>
#include <system_error>

#include "strand/error.hpp"
#include "strand/io/glob.hpp"
#include "strand/io/natural_sort.hpp"

namespace strand::io {

namespace fs = std::filesystem;

const char* toString(InputKind kind) {
  switch (kind) {
    case InputKind::Image:
      return "image";
    case InputKind::Sequence:
      return "image sequence";
    case InputKind::Video:
      return "video";
    case InputKind::Camera:
      return "camera";
  }
  return "input";
}

bool isImageFile(std::string_view path) {
  static constexpr std::array<std::string_view, 21> kExtensions = {
      "png", "jpg", "jpeg", "jpe", "jp2", "bmp", "dib", "tif", "tiff", "webp", "pbm",
      "pgm", "ppm", "pxm",  "pnm", "pfm", "sr",  "ras", "exr", "hdr",  "pic"};
  const std::string name = fs::path(path).filename().string();
  const std::size_t dot = name.rfind('.');
  if (dot == std::string::npos || dot == 0) return false;
  std::string ext = name.substr(dot + 1);
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](char c) { return (c >= 'A' && c <= 'Z') ? static_cast<char>(c - 'A' + 'a') : c; });
  return std::find(kExtensions.begin(), kExtensions.end(), ext) != kExtensions.end();
}

namespace {

constexpr std::string_view kCameraPrefix = "camera:";

int parseCamera(const std::string& text) {
  const std::string_view digits = std::string_view(text).substr(kCameraPrefix.size());
  int index = -1;
  const auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), index);
  require(!digits.empty() && ec == std::errc() && end == digits.data() + digits.size() && index >= 0,
          ErrorCode::InvalidArgument, text, "expected camera:N with N a device number (0, 1, ...)");
  return index;
}

std::vector<std::string> listImageFolder(const std::string& folder) {
  std::error_code ec;
  std::vector<std::string> names;
  for (fs::directory_iterator it(folder, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    std::error_code fileEc;
    if (name[0] != '.' && isImageFile(name) && it->is_regular_file(fileEc)) names.push_back(name);
  }
  require(!ec, ErrorCode::Io, folder, "cannot list folder: " + ec.message());
  require(!names.empty(), ErrorCode::Io, folder,
          "the folder holds no image files (png, jpg, tif, bmp, ...; see isImageFile)");
  naturalSort(names);
  std::vector<std::string> files;
  files.reserve(names.size());
  for (const auto& name : names) files.push_back((fs::path(folder) / name).string());
  return files;
}

}  // namespace

Input resolveInput(const std::string& text) {
  require(!text.empty(), ErrorCode::InvalidArgument, "INPUT", "the input is empty");
  Input in;
  in.text = text;
  if (text.starts_with(kCameraPrefix)) {
    in.kind = InputKind::Camera;
    in.camera = parseCamera(text);
    return in;
  }
  if (text.find("://") != std::string::npos) {
    in.kind = InputKind::Video;
    in.files = {text};
    return in;
  }
  std::error_code ec;
  const fs::file_status status = fs::status(text, ec);
  if (fs::is_directory(status)) {
    in.kind = InputKind::Sequence;
    in.files = listImageFolder(text);
    return in;
  }
  if (fs::exists(status)) {
    in.kind = isImageFile(text) ? InputKind::Image : InputKind::Video;
    in.files = {text};
    return in;
  }
  if (hasWildcards(text)) {
    in.kind = InputKind::Sequence;
    in.files = expandGlob(text);
    return in;
  }
  throw Error(ErrorCode::Io, text, "no such file or folder");
}

}  // namespace strand::io
