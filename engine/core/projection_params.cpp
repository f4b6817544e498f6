#include <cmath>
#include <string>

#include "strand/error.hpp"
#include "strand/projection.hpp"

namespace strand {
namespace {

void validateCamera(const ProjectionCamera& c, const std::string& ctx) {
  for (double v : {c.fx, c.fy, c.cx, c.cy, c.skew}) {
    require(std::isfinite(v), ErrorCode::InvalidArgument, ctx, "intrinsics must be finite");
  }
  require(c.fx > 0.0 && c.fy > 0.0, ErrorCode::InvalidArgument, ctx,
          "focal lengths must be positive, got fx " + std::to_string(c.fx) + ", fy " + std::to_string(c.fy));
  for (double v : c.distortion) {
    require(std::isfinite(v), ErrorCode::InvalidArgument, ctx, "distortion coefficients must be finite");
  }
  for (double v : c.translation) {
    require(std::isfinite(v), ErrorCode::InvalidArgument, ctx, "translation must be finite");
  }
  // R R^T = I to 1e-6: the Jacobian assumes a rigid (or mirrored) motion.
  const auto& r = c.rotation;
  for (double v : r) require(std::isfinite(v), ErrorCode::InvalidArgument, ctx, "rotation must be finite");
  double worst = 0.0;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      double dot = 0.0;
      for (int k = 0; k < 3; ++k) dot += r[3 * i + k] * r[3 * j + k];
      worst = std::max(worst, std::fabs(dot - (i == j ? 1.0 : 0.0)));
    }
  }
  require(worst <= 1e-6, ErrorCode::InvalidArgument, ctx,
          "rotation is not orthogonal (|R R^T - I| = " + std::to_string(worst) + ")");
}

}  // namespace

void ProjectionParams::validate() const {
  validateCamera(left, "projection: left camera");
  validateCamera(right, "projection: right camera");
  require(std::isfinite(minDepth) && minDepth >= 0.0, ErrorCode::InvalidArgument, "projection",
          "minDepth must be finite and >= 0, got " + std::to_string(minDepth));
  require(std::isfinite(rcond) && rcond > 0.0 && rcond < 1.0, ErrorCode::InvalidArgument, "projection",
          "rcond must be in (0, 1), got " + std::to_string(rcond));
}

std::vector<float> ProjectionParams::packed() const {
  std::vector<float> out(2 * kCameraFloats, 0.0f);
  const ProjectionCamera* cams[2] = {&left, &right};
  for (int v = 0; v < 2; ++v) {
    const ProjectionCamera& c = *cams[v];
    float* p = out.data() + v * kCameraFloats;
    for (int i = 0; i < 9; ++i) p[i] = static_cast<float>(c.rotation[i]);
    for (int i = 0; i < 3; ++i) p[9 + i] = static_cast<float>(c.translation[i]);
    p[12] = static_cast<float>(c.fx);
    p[13] = static_cast<float>(c.fy);
    p[14] = static_cast<float>(c.cx);
    p[15] = static_cast<float>(c.cy);
    p[16] = static_cast<float>(c.skew);
    for (int i = 0; i < 5; ++i) p[17 + i] = static_cast<float>(c.distortion[i]);
  }
  return out;
}

}  // namespace strand
