// Where a sequence's per-frame files go: a folder, created when missing,
// with one file per frame named after the source frame index, so a result
// names the frame a person finds at that position in the video or folder.
#pragma once

#include <string>

namespace strand::io {

// Creates path (and its parents) when missing. Throws Io naming what (the
// option or argument) and the path when it is a file or cannot be created.
void ensureOutputFolder(const std::string& path, const std::string& what);

// "frame_000123_vesselness.tif" for (123, "vesselness", ".tif").
std::string frameFileName(int index, const std::string& what, const std::string& extension);

}  // namespace strand::io
