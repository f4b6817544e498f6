// Planar-mirror (catadioptric) stereo, Jackson 2016 ch. 4.
//
// Frames: everything is in the real camera's frame (x right, y down, z
// forward, lengths in the pattern's units, mm). The mirror is the plane
// {X : n.X = d} with unit normal n pointing from the camera towards the
// mirror and d > 0 the camera-to-plane distance. Reflecting in it is
//   G = [[I - 2 n n^T, 2 d n], [0, 1]]                              (Eq. 4.1)
// (det G = -1, G = G^-1). The camera sees a point X in the mirror where it
// would see G X directly, so the mirrored view is the virtual camera
// View{K, Pose{I - 2 n n^T, 2 d n}}: the same intrinsics and a left-handed
// frame whose centre 2 d n is the camera's reflection.
//
// Parameters (Eq. 4.4): n = (cos(theta) cos(phi), sin(theta) cos(phi), sin(phi)),
// d = r; the thesis' nominal set-up is theta = 0, phi = 45 deg, r = 3 sqrt(2) m.
#pragma once

#include <Eigen/Core>
#include <array>
#include <opencv2/core.hpp>

#include "strand/geometry/camera_model.hpp"
#include "strand/geometry/triangulation.hpp"

namespace strand::geometry {

struct MirrorParams {
  double theta = 0;                  // azimuth of n in the camera's x-y plane (radians)
  double phi = 0.78539816339744831;  // elevation of n from that plane (radians); 45 deg
  double r = 1;                      // d, camera-to-mirror distance (length units, > 0)
};

// n(theta, phi); dn (optional) receives [dn/dtheta, dn/dphi].
Eigen::Vector3d mirrorNormal(const MirrorParams& x, Eigen::Matrix<double, 3, 2>* dn = nullptr);
// (theta, phi, r) of the plane n.X = d; n is normalised and the pair
// flipped so that d > 0. Throws InvalidArgument for a zero or non-finite n
// or a plane through the camera centre (d = 0).
MirrorParams mirrorParamsFromPlane(const Eigen::Vector3d& n, double d);

// G of Eq. 4.1 from a unit normal and distance.
Eigen::Matrix4d mirrorTransform(const Eigen::Vector3d& n, double d);
// G(theta, phi, r); dG (optional) receives dG/dtheta, dG/dphi, dG/dr.
Eigen::Matrix4d mirrorTransform(const MirrorParams& x, std::array<Eigen::Matrix4d, 3>* dG = nullptr);

// The virtual camera (see above): det(pose.R) = -1.
View virtualView(const Intrinsics& camera, const MirrorParams& x);
View virtualView(const Intrinsics& camera, const Eigen::Matrix4d& G);

// Pixel where the camera sees X (real-camera frame) in the mirror, with the
// Jacobians d uv / d(theta, phi, r) and d uv / dX (both optional). Throws
// InvalidArgument when the mirror image G X is behind the camera.
Eigen::Vector2d projectMirrored(const Intrinsics& camera, const MirrorParams& x, const Eigen::Vector3d& X,
                                Matrix23d* dUvdParams = nullptr, Matrix23d* dUvdX = nullptr);

// Where the direct and the mirrored view lie in one frame. Both must be
// non-empty and inside the frame; they may not overlap.
struct ViewRegions {
  cv::Rect direct;
  cv::Rect mirror;
};
// The default: the frame split at mid-width, the mirror on the right
// (mirrorOnRight) or on the left.
ViewRegions defaultRegions(cv::Size frame, bool mirrorOnRight = true);
// Throws InvalidArgument naming the bad region.
void validateRegions(const ViewRegions& regions, cv::Size frame);

struct SplitFrame {
  cv::Mat direct;  // ROI of the frame (shares its pixels)
  cv::Mat mirror;  // ROI of the frame; pass flipMirror to get a flipped copy
  cv::Point directOffset;
  cv::Point mirrorOffset;
  bool mirrorFlipped = false;
};
// Splits a frame into its two views. With flipMirror the mirror view is
// flipped left-right (a copy) so that it reads like a direct view;
// mirrorToFrame() maps its points back to frame pixels.
SplitFrame splitCatadioptric(const cv::Mat& frame, const ViewRegions& regions, bool flipMirror = false);
// Frame pixel of a point found in split.direct / split.mirror.
Eigen::Vector2d directToFrame(const SplitFrame& split, const Eigen::Vector2d& p);
Eigen::Vector2d mirrorToFrame(const SplitFrame& split, const Eigen::Vector2d& p);

// Triangulates one point from its pixel in the direct view and in the
// mirror, through the real and the virtual camera (frame pixels, real-camera
// frame result).
TriangulatedPoint reconstructCatadioptric(const Intrinsics& camera, const MirrorParams& mirror,
                                          const Eigen::Vector2d& uvDirect, const Eigen::Vector2d& uvMirror,
                                          const TriangulationOptions& options = {});

}  // namespace strand::geometry
