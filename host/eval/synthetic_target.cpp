#include "strand/eval/synthetic_target.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "strand/error.hpp"

namespace strand::eval {

double patternReflectance(const geometry::PatternSpec& p, double x, double y) {
  const double s = p.spacing;
  const int W = p.grid.width, H = p.grid.height;
  if (p.kind == geometry::PatternKind::Chessboard) {
    // (W+1) x (H+1) squares around the inner corners, then a white border.
    if (x < -2 * s || x > (W + 1) * s || y < -2 * s || y > (H + 1) * s) return -1;
    if (x < -s || x > W * s || y < -s || y > H * s) return 1;
    const long ix = static_cast<long>(std::floor(x / s)), iy = static_cast<long>(std::floor(y / s));
    return ((ix + iy) & 1) ? 1.0 : 0.0;
  }
  if (x < -s || x > W * s || y < -s || y > H * s) return -1;
  const double i = std::clamp(std::round(x / s), 0.0, double(W - 1)),
               j = std::clamp(std::round(y / s), 0.0, double(H - 1));
  const double r = 0.5 * p.circleDiameter * s;
  return std::hypot(x - i * s, y - j * s) <= r ? 0.0 : 1.0;
}

void drawTarget(cv::Mat& image, const geometry::View& view, const geometry::PatternSpec& pattern,
                const geometry::Pose& patternToWorld, cv::Rect region, int supersample) {
  geometry::validatePattern(pattern);
  require(image.type() == CV_8UC1 && !image.empty(), ErrorCode::InvalidImage, "drawTarget",
          "expected an 8-bit grey image");
  require(supersample >= 1 && supersample <= 16, ErrorCode::InvalidArgument, "drawTarget",
          "supersample must be 1..16");
  const cv::Rect all(0, 0, image.cols, image.rows);
  region = region.empty() ? all : (region & all);
  // Only pixels near the target's projected outline need rays.
  const double s = pattern.spacing;
  const double x0 = -2 * s, x1 = (pattern.grid.width + 1) * s, y0 = -2 * s,
               y1 = (pattern.grid.height + 1) * s;
  double umin = 1e300, umax = -1e300, vmin = 1e300, vmax = -1e300;
  bool bounded = true;
  for (int k = 0; k <= 40 && bounded; ++k) {
    const double a = k / 40.0;
    for (const Eigen::Vector2d& q :
         {Eigen::Vector2d(x0 + a * (x1 - x0), y0), Eigen::Vector2d(x0 + a * (x1 - x0), y1),
          Eigen::Vector2d(x0, y0 + a * (y1 - y0)), Eigen::Vector2d(x1, y0 + a * (y1 - y0))}) {
      const Eigen::Vector3d X = patternToWorld.R * Eigen::Vector3d(q.x(), q.y(), 0) + patternToWorld.t;
      Eigen::Vector2d uv;
      if (!geometry::tryProjectPixel(view, X, &uv)) {
        bounded = false;
        break;
      }
      umin = std::min(umin, uv.x());
      umax = std::max(umax, uv.x());
      vmin = std::min(vmin, uv.y());
      vmax = std::max(vmax, uv.y());
    }
  }
  if (bounded) {
    const cv::Rect box(static_cast<int>(std::floor(umin)) - 3, static_cast<int>(std::floor(vmin)) - 3,
                       static_cast<int>(std::ceil(umax - umin)) + 7,
                       static_cast<int>(std::ceil(vmax - vmin)) + 7);
    region &= box;
  }
  const Eigen::Vector3d C = geometry::viewCentre(view);
  const Eigen::Vector3d N = patternToWorld.R.col(2), P0 = patternToWorld.t;
  const Eigen::Matrix3d Rt = view.pose.R.transpose();
  const int n = supersample;
  const Eigen::Matrix3d& K = view.camera.K;
  for (int v = region.y; v < region.y + region.height; ++v) {
    auto* row = image.ptr<unsigned char>(v);
    for (int u = region.x; u < region.x + region.width; ++u) {
      // Undistort the pixel centre once; sub-samples (a fraction of a pixel
      // away) follow from the local inverse Jacobian, exact to ~1e-6 px.
      Eigen::Vector2d xy0;
      try {
        xy0 = geometry::pixelToNormalized(view.camera, Eigen::Vector2d(u, v));
      } catch (const Error&) {
        continue;
      }
      Eigen::Matrix2d Jd;
      geometry::distortNormalized(view.camera.distortion, xy0, &Jd);
      const Eigen::Matrix2d inv = (K.topLeftCorner<2, 2>() * Jd).inverse();
      double sum = 0;
      int hits = 0;
      for (int sy = 0; sy < n; ++sy) {
        for (int sx = 0; sx < n; ++sx) {
          const Eigen::Vector2d off((sx + 0.5) / n - 0.5, (sy + 0.5) / n - 0.5);
          const Eigen::Vector2d xy = xy0 + inv * off;
          const Eigen::Vector3d dir = Rt * Eigen::Vector3d(xy.x(), xy.y(), 1);
          const double den = N.dot(dir);
          if (std::abs(den) < 1e-12) continue;
          const double lambda = N.dot(P0 - C) / den;
          if (!(lambda > 0)) continue;
          const Eigen::Vector3d q = patternToWorld.R.transpose() * (C + lambda * dir - P0);
          const double refl = patternReflectance(pattern, q.x(), q.y());
          if (refl < 0) continue;
          sum += refl;
          ++hits;
        }
      }
      if (hits == 0) continue;
      const double total = n * n;
      const double value = (sum * 235.0 + 15.0 * hits + (total - hits) * row[u]) / total;
      row[u] = cv::saturate_cast<unsigned char>(value);
    }
  }
}

geometry::Pose lookAt(const Eigen::Vector3d& centre, const Eigen::Vector3d& target,
                      const Eigen::Vector3d& down) {
  const Eigen::Vector3d z = (target - centre).normalized();
  Eigen::Vector3d y = down - z * z.dot(down);
  require(y.norm() > 1e-9 && z.allFinite(), ErrorCode::InvalidArgument, "lookAt",
          "view direction is parallel to 'down'");
  y.normalize();
  const Eigen::Vector3d x = y.cross(z);
  geometry::Pose p;
  p.R.row(0) = x;
  p.R.row(1) = y;
  p.R.row(2) = z;
  p.t = -p.R * centre;
  return p;
}

cv::Mat renderTarget(cv::Size size, const geometry::View& view, const geometry::PatternSpec& pattern,
                     const geometry::Pose& patternToWorld, int supersample, int background) {
  cv::Mat image(size, CV_8UC1, cv::Scalar(std::clamp(background, 0, 255)));
  drawTarget(image, view, pattern, patternToWorld, {}, supersample);
  return image;
}

}  // namespace strand::eval
