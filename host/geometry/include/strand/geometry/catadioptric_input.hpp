// geometry::ViewRegions as io's catadioptric rectangles, so that a
// catadioptric video is read with the same regions the mirror calibration
// and reconstruction use (io sits below geometry and takes plain cv::Rects).
//
//   auto stereo = io::splitStream(io::openSource("clip.mp4"), geometry::defaultCatadioptricRects());
#pragma once

#include "strand/geometry/mirror.hpp"
#include "strand/io/stereo_layout.hpp"
#include "strand/io/stereo_source.hpp"

namespace strand::geometry {

// direct -> direct, mirror -> mirror; flipMirror as in splitCatadioptric.
io::CatadioptricRects toCatadioptricRects(const ViewRegions& regions, bool flipMirror = false);

// defaultRegions() for the size of the first frame, for io::splitStream.
io::RectsForSize defaultCatadioptricRects(bool mirrorOnRight = true, bool flipMirror = false);

}  // namespace strand::geometry
