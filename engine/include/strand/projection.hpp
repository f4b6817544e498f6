// Batched projection of 3-D curve samples and their (t, n, b) frames into
// the two views of a calibrated rig, and the least-squares deprojection of a
// pair of 2-D displacements into one 3-D displacement (Jackson 2016,
// section 3.6.5, Eq. 3.16). One host-side description for the cpu, vulkan
// and opencl implementations (engine/cpu/projection.cpp,
// engine/gpu/projection.cpp, shaders/projection.comp, kernels/projection.cl,
// engine/stages/projection_stage.cpp; program "projection", entries
// "project" and "deproject"). The double-precision reference and the API the
// tracker uses live in strand/geometry/projection.hpp.
//
// Point batches are float images: N samples are an N x 1 (or any W x H with
// W H = N) frame, one sample per pixel, each quantity a port of at most four
// channels. Model per view, camera-frame point Xc = R X + t:
//   x = Xc/Zc, y = Yc/Zc, r2 = x^2 + y^2, k = 1 + k1 r2 + k2 r2^2 + k3 r2^3
//   x' = x k + 2 p1 x y + p2 (r2 + 2 x^2),  y' = y k + p1 (r2 + 2 y^2) + 2 p2 x y
//   u = fx x' + skew y' + cx,  v = fy y' + cy          (cv::projectPoints)
// J = d(u, v)/dX (2x3, world frame). A sample is valid in a view when every
// input is finite and Zc > minDepth; invalid samples write zeros and valid 0.
#pragma once

#include <array>
#include <memory>
#include <vector>

#include "strand/stage.hpp"

namespace strand {

// One pinhole camera with OpenCV distortion, posed in the world frame.
struct ProjectionCamera {
  double fx = 1.0, fy = 1.0, cx = 0.0, cy = 0.0, skew = 0.0;
  std::array<double, 5> distortion{0, 0, 0, 0, 0};  // k1 k2 p1 p2 k3
  // camera-from-world rotation, row-major. Orthogonal; det -1 is allowed
  // (the mirrored, left-handed virtual camera of a catadioptric rig).
  std::array<double, 9> rotation{1, 0, 0, 0, 1, 0, 0, 0, 1};
  std::array<double, 3> translation{0, 0, 0};
};

struct ProjectionParams {
  ProjectionCamera left, right;
  // Samples with camera depth Zc <= minDepth (world units) are invalid in
  // that view: behind the camera or on its focal plane. 0 matches the host
  // model (strand/geometry/camera_model.hpp: depth must be > 0).
  double minDepth = 0.0;
  // Deprojection: the 4x3 system is rejected (valid 0) when a diagonal entry
  // of its QR factor falls below rcond times the largest column norm.
  double rcond = 1e-6;

  void validate() const;
  // Device layout: per view 24 floats R(9) t(3) fx fy cx cy skew k1 k2 p1 p2
  // k3, then 2 pad; left at 0, right at kCameraFloats.
  static constexpr int kCameraFloats = 24;
  std::vector<float> packed() const;
};

enum class ProjectionView { Left, Right };

// in: "points", "tangents", "normals", "binormals" (3 ch each); out, per
// view V in {left, right}: "V_pixel" (2 ch u v), "V_jacobian_u" and
// "V_jacobian_v" (3 ch, the rows of J), "V_tangent", "V_normal",
// "V_binormal" (2 ch: J t, J n, J b) and "V_valid" (1 ch, 1 or 0).
std::unique_ptr<Stage> makeProjectStage(const ProjectionParams& params);

// in: "points", "tangents", "normals", "binormals" (3 ch) and
// "left_displacement", "right_displacement" (2 ch, pixels); out:
// "displacement" (3 ch, alpha t + beta n + gamma b, world units),
// "coefficients" (3 ch alpha beta gamma), "deprojection_residual" (1 ch,
// |A c - d| in pixels) and "deprojection_valid" (1 ch). A = [J_l t, J_l n,
// J_l b; J_r t, J_r n, J_r b] is rebuilt from the samples, so the stage
// needs no 6-channel inputs.
std::unique_ptr<Stage> makeDeprojectStage(const ProjectionParams& params);

}  // namespace strand
