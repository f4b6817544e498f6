#include "strand/geometry/mirror.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <opencv2/core.hpp>
#include <string>

#include "strand/error.hpp"

namespace strand::geometry {

Eigen::Vector3d mirrorNormal(const MirrorParams& x, Eigen::Matrix<double, 3, 2>* dn) {
  const double ct = std::cos(x.theta), st = std::sin(x.theta), cp = std::cos(x.phi), sp = std::sin(x.phi);
  if (dn) {
    dn->col(0) << -st * cp, ct * cp, 0;
    dn->col(1) << -ct * sp, -st * sp, cp;
  }
  return {ct * cp, st * cp, sp};
}

MirrorParams mirrorParamsFromPlane(const Eigen::Vector3d& nIn, double d) {
  require(nIn.allFinite() && std::isfinite(d), ErrorCode::InvalidArgument, "mirror", "plane is not finite");
  const double len = nIn.norm();
  require(len > 0, ErrorCode::InvalidArgument, "mirror", "mirror normal is zero");
  Eigen::Vector3d n = nIn / len;
  d /= len;
  require(d != 0, ErrorCode::InvalidArgument, "mirror",
          "mirror plane passes through the camera centre (d = 0)");
  if (d < 0) {
    n = -n;
    d = -d;
  }
  MirrorParams x;
  x.phi = std::asin(std::clamp(n.z(), -1.0, 1.0));
  x.theta = (std::hypot(n.x(), n.y()) > 0) ? std::atan2(n.y(), n.x()) : 0.0;
  x.r = d;
  return x;
}

Eigen::Matrix4d mirrorTransform(const Eigen::Vector3d& n, double d) {
  Eigen::Matrix4d G = Eigen::Matrix4d::Identity();
  G.topLeftCorner<3, 3>() = Eigen::Matrix3d::Identity() - 2 * n * n.transpose();
  G.topRightCorner<3, 1>() = 2 * d * n;
  return G;
}

Eigen::Matrix4d mirrorTransform(const MirrorParams& x, std::array<Eigen::Matrix4d, 3>* dG) {
  Eigen::Matrix<double, 3, 2> dn;
  const Eigen::Vector3d n = mirrorNormal(x, &dn);
  if (dG) {
    for (int k = 0; k < 2; ++k) {
      const Eigen::Vector3d nk = dn.col(k);
      Eigen::Matrix4d D = Eigen::Matrix4d::Zero();
      D.topLeftCorner<3, 3>() = -2 * (nk * n.transpose() + n * nk.transpose());
      D.topRightCorner<3, 1>() = 2 * x.r * nk;
      (*dG)[static_cast<std::size_t>(k)] = D;
    }
    Eigen::Matrix4d Dr = Eigen::Matrix4d::Zero();
    Dr.topRightCorner<3, 1>() = 2 * n;
    (*dG)[2] = Dr;
  }
  return mirrorTransform(n, x.r);
}

View virtualView(const Intrinsics& camera, const Eigen::Matrix4d& G) {
  View v;
  v.camera = camera;
  v.pose.R = G.topLeftCorner<3, 3>();
  v.pose.t = G.topRightCorner<3, 1>();
  return v;
}

View virtualView(const Intrinsics& camera, const MirrorParams& x) {
  return virtualView(camera, mirrorTransform(x));
}

Eigen::Vector2d projectMirrored(const Intrinsics& camera, const MirrorParams& x, const Eigen::Vector3d& X,
                                Matrix23d* dUvdParams, Matrix23d* dUvdX) {
  std::array<Eigen::Matrix4d, 3> dG;
  const Eigen::Matrix4d G = mirrorTransform(x, dUvdParams ? &dG : nullptr);
  const Eigen::Vector3d Xm = G.topLeftCorner<3, 3>() * X + G.topRightCorner<3, 1>();
  Matrix23d J;
  const View real{camera, Pose{}};
  const Eigen::Vector2d uv = projectPixel(real, Xm, &J);
  if (dUvdParams) {
    const Eigen::Vector4d Xh = X.homogeneous();
    for (int k = 0; k < 3; ++k) dUvdParams->col(k) = J * (dG[static_cast<std::size_t>(k)] * Xh).head<3>();
  }
  if (dUvdX) *dUvdX = J * G.topLeftCorner<3, 3>();
  return uv;
}

ViewRegions defaultRegions(cv::Size frame, bool mirrorOnRight) {
  const int half = frame.width / 2;
  const cv::Rect left(0, 0, half, frame.height), right(half, 0, frame.width - half, frame.height);
  return mirrorOnRight ? ViewRegions{left, right} : ViewRegions{right, left};
}

void validateRegions(const ViewRegions& regions, cv::Size frame) {
  const cv::Rect all(0, 0, frame.width, frame.height);
  for (const auto& [rect, name] :
       {std::pair{regions.direct, "direct region"}, std::pair{regions.mirror, "mirror region"}}) {
    require(rect.width > 0 && rect.height > 0, ErrorCode::InvalidArgument, name, "region is empty");
    require((rect & all) == rect, ErrorCode::InvalidArgument, name,
            "region " + std::to_string(rect.x) + "," + std::to_string(rect.y) + "," +
                std::to_string(rect.width) + "," + std::to_string(rect.height) + " is not inside the " +
                std::to_string(frame.width) + "x" + std::to_string(frame.height) + " frame");
  }
  require((regions.direct & regions.mirror).area() == 0, ErrorCode::InvalidArgument, "view regions",
          "the direct and mirror regions overlap");
}

SplitFrame splitCatadioptric(const cv::Mat& frame, const ViewRegions& regions, bool flipMirror) {
  require(!frame.empty(), ErrorCode::InvalidImage, "catadioptric split", "frame is empty");
  validateRegions(regions, frame.size());
  SplitFrame s;
  s.direct = frame(regions.direct);
  s.directOffset = regions.direct.tl();
  s.mirrorOffset = regions.mirror.tl();
  if (flipMirror) {
    cv::flip(frame(regions.mirror), s.mirror, 1);
    s.mirrorFlipped = true;
  } else {
    s.mirror = frame(regions.mirror);
  }
  return s;
}

Eigen::Vector2d directToFrame(const SplitFrame& split, const Eigen::Vector2d& p) {
  return p + Eigen::Vector2d(split.directOffset.x, split.directOffset.y);
}

Eigen::Vector2d mirrorToFrame(const SplitFrame& split, const Eigen::Vector2d& p) {
  // Pixel centres are integers, so a flip maps column x to (width - 1 - x).
  const double x = split.mirrorFlipped ? (split.mirror.cols - 1) - p.x() : p.x();
  return Eigen::Vector2d(x + split.mirrorOffset.x, p.y() + split.mirrorOffset.y);
}

TriangulatedPoint reconstructCatadioptric(const Intrinsics& camera, const MirrorParams& mirror,
                                          const Eigen::Vector2d& uvDirect, const Eigen::Vector2d& uvMirror,
                                          const TriangulationOptions& options) {
  require(mirror.r > 0 && std::isfinite(mirror.r) && std::isfinite(mirror.theta) && std::isfinite(mirror.phi),
          ErrorCode::InvalidArgument, "mirror", "mirror parameters must be finite with r > 0");
  return triangulate(std::vector<View>{View{camera, Pose{}}, virtualView(camera, mirror)},
                     {uvDirect, uvMirror}, options);
}

}  // namespace strand::geometry
