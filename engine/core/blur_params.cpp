#include <algorithm>
#include <cmath>
#include <string>

#include "strand/directional_blur.hpp"
#include "strand/error.hpp"

namespace strand {

int BlurParams::radiusFor(float sigma) {
  return std::max(1, static_cast<int>(std::ceil(3.0f * sigma - 1e-4f)));
}

void BlurParams::validate(int width, int height) const {
  const std::string ctx = "directional blur";
  require(std::isfinite(sigma) && sigma > 0.0f, ErrorCode::InvalidArgument, ctx,
          "blur sigma must be a positive finite number, got " + std::to_string(sigma));
  require(sigma <= 16.0f, ErrorCode::InvalidArgument, ctx,
          "blur sigma must be at most 16 pixels, got " + std::to_string(sigma));
  if (width > 0 && height > 0) {
    const int r = radiusFor(sigma);
    require(2 * r + 1 <= std::min(width, height), ErrorCode::InvalidArgument, ctx,
            "blur sigma " + std::to_string(sigma) + " needs a " + std::to_string(2 * r + 1) +
                "-pixel window, larger than the image");
  }
}

std::vector<float> makeBlurWindow(float sigma) {
  const int r = BlurParams::radiusFor(sigma);
  const int n = 2 * r + 1;
  std::vector<double> g(static_cast<std::size_t>(n) * n);
  double sum = 0;
  for (int s = -r; s <= r; ++s) {
    for (int l = -r; l <= r; ++l) {
      const double w = std::exp(-(l * l + s * s) / (2.0 * sigma * sigma));
      g[static_cast<std::size_t>(s + r) * n + (l + r)] = w;
      sum += w;
    }
  }
  std::vector<float> out(g.size());
  for (std::size_t i = 0; i < g.size(); ++i) out[i] = static_cast<float>(g[i] / sum);
  return out;
}

}  // namespace strand
