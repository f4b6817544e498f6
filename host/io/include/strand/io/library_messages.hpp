// libpng, libjpeg, libtiff and OpenCV's decoders print their own lines on
// stderr before Strand's one-line error (docs/reliability.md, issue 13 item
// 8). Decoding runs with stderr captured; what the libraries said is folded
// into the error.
#pragma once

#include <functional>
#include <opencv2/core.hpp>
#include <string>

namespace strand::io {

// Runs `work` with the process's stderr (fd 2) redirected to a temporary
// file and returns what was written there. One capture at a time (a mutex):
// a line another thread writes meanwhile is captured too, and
// decodeImageFile passes it on. An exception from `work` propagates after
// stderr is restored; its captured text is then in `*captured` if given.
std::string captureStderr(const std::function<void()>& work, std::string* captured = nullptr);

// The captured lines as one clause: trimmed, OpenCV's file:line noise
// dropped, repeats removed, joined by "; ", at most about 300 characters.
std::string foldLibraryMessages(const std::string& text);

// cv::imread(path, flags) with stderr captured. An empty result or an
// OpenCV exception throws Io naming `path` (`what` says which input, e.g.
// "frame 3 of clip/") with the libraries' words. On success their text
// (warnings) is written back to stderr unchanged.
cv::Mat decodeImageFile(const std::string& path, int flags, const std::string& what = "");

}  // namespace strand::io
