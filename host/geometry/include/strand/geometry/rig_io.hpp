// Calibration files: OpenCV FileStorage YAML with the names OpenCV's stereo
// calibration uses, so files move between Strand and OpenCV programs.
//
//   rig.yml:    image_width, image_height, K1, D1, K2, D2, R, T, E, F, R1, R2, P1, P2, Q
//   camera.yml: image_width, image_height, K (or camera_matrix, or K1) and
//               D (or distortion_coefficients, or D1); a rig file is a valid camera file
//   mirror.yml: mirror_normal (3x1), mirror_distance, G (4x4), plus mirror_theta,
//               mirror_phi (radians), rms_direct, rms_mirror (px), iterations, converged
//
// Reading checks every field's presence, shape and finiteness, and that K
// is a camera matrix, R a rotation and T a non-zero baseline; any failure
// is Error(Io) naming the file and the field.
#pragma once

#include <string>

#include "strand/geometry/camera.hpp"
#include "strand/geometry/mirror.hpp"

namespace strand::geometry {

void writeRig(const std::string& path, const StereoRig& rig);
StereoRig readRig(const std::string& path);

void writeCamera(const std::string& path, const Intrinsics& camera);
Intrinsics readCamera(const std::string& path);

// What a mirror calibration file holds (mirror_calibration.hpp fills it).
struct MirrorFile {
  MirrorParams params;
  double rmsDirect = 0, rmsMirror = 0;  // px
  int iterations = 0;
  bool converged = false;
};
void writeMirror(const std::string& path, const MirrorFile& mirror);
// Also checks |n| = 1, d > 0 and that G is Eq. 4.1 of (n, d).
MirrorFile readMirror(const std::string& path);

}  // namespace strand::geometry
