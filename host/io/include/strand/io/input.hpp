// What an INPUT string names. Every command that takes frames accepts one
// string, so the rules that tell an image, an image sequence, a video and a
// camera apart live here, in one place:
//
//   camera:N          camera N (cv::VideoCapture(N))
//   scheme://...      a network stream, handed to cv::VideoCapture as is
//   an existing file  an image when its extension is one cv::imread reads
//                     (isImageFile), otherwise a video for cv::VideoCapture
//   an existing dir   the images in it (isImageFile), in natural order
//   a pattern         dir/*.png (glob.hpp), in natural order
//
// A path that exists is taken literally even when it holds '*', '?' or '['.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace strand::io {

enum class InputKind {
  Image,     // one image file
  Sequence,  // a folder or glob of image files
  Video,     // a file or stream that cv::VideoCapture opens
  Camera,    // camera:N
};
const char* toString(InputKind kind);

struct Input {
  InputKind kind = InputKind::Image;
  std::string text;                // the INPUT string as given, for messages
  std::vector<std::string> files;  // Image: the file; Sequence: its files in order
  int camera = -1;                 // Camera: the device index
};

// Classifies text by the rules above and lists a sequence's files. Throws
// InvalidArgument for an empty string or a bad camera:N, Io naming the path
// when it does not exist, and Io naming the pattern or folder when it holds
// no image.
Input resolveInput(const std::string& text);

// True when the file extension (case-insensitive) is one of OpenCV's image
// formats: png, jpg, jpeg, jpe, jp2, bmp, dib, tif, tiff, webp, pbm, pgm,
// ppm, pxm, pnm, pfm, sr, ras, exr, hdr, pic.
bool isImageFile(std::string_view path);

}  // namespace strand::io
