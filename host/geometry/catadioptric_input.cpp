#include "strand/geometry/catadioptric_input.hpp"

namespace strand::geometry {

io::CatadioptricRects toCatadioptricRects(const ViewRegions& regions, bool flipMirror) {
  return io::CatadioptricRects{regions.direct, regions.mirror, flipMirror};
}

io::RectsForSize defaultCatadioptricRects(bool mirrorOnRight, bool flipMirror) {
  return [mirrorOnRight, flipMirror](cv::Size frame) {
    return toCatadioptricRects(defaultRegions(frame, mirrorOnRight), flipMirror);
  };
}

}  // namespace strand::geometry
