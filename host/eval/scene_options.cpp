#include "strand/eval/scene_options.hpp"

#include <cmath>
#include <string>

#include "strand/error.hpp"

namespace strand::eval {

void requireSceneSize(int width, int height, int minSide, int maxSide) {
  const std::string size = std::to_string(width) + "x" + std::to_string(height);
  require(width >= minSide && height >= minSide && width <= maxSide && height <= maxSide,
          ErrorCode::InvalidArgument, "--size",
          "width and height must be " + std::to_string(minSide) + ".." + std::to_string(maxSide) +
              " pixels, got " + size);
  require(height * 2 >= width && height <= 2 * width, ErrorCode::InvalidArgument, "--size",
          "height must be between half and twice the width, got " + size);
}

void requireSceneFps(double fps) {
  require(std::isfinite(fps) && fps > 0 && fps <= 1000, ErrorCode::InvalidArgument, "--fps",
          "must be in (0, 1000] frames per second");
}

}  // namespace strand::eval
