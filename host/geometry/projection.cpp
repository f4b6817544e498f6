#include "strand/geometry/projection.hpp"

#include <Eigen/SVD>
#include <string>

#include "strand/error.hpp"

namespace strand::geometry {
namespace {

std::string str(const Eigen::Vector3d& v) {
  return "(" + std::to_string(v.x()) + ", " + std::to_string(v.y()) + ", " + std::to_string(v.z()) + ")";
}

bool finiteFrame(const CurveFrame& f) {
  return f.point.allFinite() && f.tangent.allFinite() && f.normal.allFinite() && f.binormal.allFinite();
}

}  // namespace

std::optional<FrameProjection> tryProjectFrame(const View& view, const CurveFrame& frame) {
  if (!finiteFrame(frame)) return std::nullopt;
  FrameProjection p;
  if (!tryProjectPixel(view, frame.point, &p.pixel, &p.jacobian)) return std::nullopt;
  p.depth = depthInView(view, frame.point);
  p.tangent = p.jacobian * frame.tangent;
  p.normal = p.jacobian * frame.normal;
  p.binormal = p.jacobian * frame.binormal;
  if (!p.pixel.allFinite() || !p.jacobian.allFinite()) return std::nullopt;
  return p;
}

// The checked projection, with `where` naming the view (and sample).
static FrameProjection projectChecked(const View& view, const CurveFrame& frame, const std::string& where) {
  require(finiteFrame(frame), ErrorCode::InvalidArgument, where, "curve sample or its frame is not finite");
  std::optional<FrameProjection> p = tryProjectFrame(view, frame);
  if (!p) {
    throw Error(ErrorCode::InvalidArgument, where,
                "point " + str(frame.point) + " is behind the camera (depth " +
                    std::to_string(depthInView(view, frame.point)) + " <= 0)");
  }
  return *p;
}

FrameProjection projectFrame(const View& view, const CurveFrame& frame) {
  return projectChecked(view, frame, "project");
}

StereoFrameProjection projectStereo(const View& left, const View& right, const CurveFrame& frame) {
  return {projectChecked(left, frame, "project (left view)"),
          projectChecked(right, frame, "project (right view)")};
}

StereoFrameProjection projectStereo(const StereoRig& rig, const CurveFrame& frame) {
  return projectStereo(leftView(rig), rightView(rig), frame);
}

std::vector<StereoFrameProjection> projectStereo(const StereoRig& rig, std::span<const CurveFrame> frames) {
  const View l = leftView(rig), r = rightView(rig);
  std::vector<StereoFrameProjection> out;
  out.reserve(frames.size());
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const std::string n = std::to_string(i);
    out.push_back({projectChecked(l, frames[i], "project (sample " + n + ", left view)"),
                   projectChecked(r, frames[i], "project (sample " + n + ", right view)")});
  }
  return out;
}

Eigen::Matrix<double, 4, 3> deprojectionSystem(const StereoFrameProjection& p) {
  Eigen::Matrix<double, 4, 3> A;
  A.block<2, 1>(0, 0) = p.left.tangent;
  A.block<2, 1>(0, 1) = p.left.normal;
  A.block<2, 1>(0, 2) = p.left.binormal;
  A.block<2, 1>(2, 0) = p.right.tangent;
  A.block<2, 1>(2, 1) = p.right.normal;
  A.block<2, 1>(2, 2) = p.right.binormal;
  return A;
}

Deprojection deproject(const StereoFrameProjection& projection, const CurveFrame& frame,
                       const Eigen::Vector2d& leftDisplacement, const Eigen::Vector2d& rightDisplacement,
                       double rcond) {
  const std::string ctx = "deproject";
  require(rcond > 0 && rcond < 1, ErrorCode::InvalidArgument, ctx, "rcond must be in (0, 1)");
  require(leftDisplacement.allFinite() && rightDisplacement.allFinite(), ErrorCode::InvalidArgument, ctx,
          "displacements are not finite");
  require(finiteFrame(frame), ErrorCode::InvalidArgument, ctx, "curve frame is not finite");
  const Eigen::Matrix<double, 4, 3> A = deprojectionSystem(projection);
  require(A.allFinite(), ErrorCode::InvalidArgument, ctx, "projected basis is not finite");
  const Eigen::JacobiSVD<Eigen::Matrix<double, 4, 3>> svd(A, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::Vector3d s = svd.singularValues();
  require(s(0) > 0 && s(2) > rcond * s(0), ErrorCode::InvalidArgument, ctx,
          "the 4x3 system of Eq. 3.16 is rank-deficient (singular values " + std::to_string(s(0)) + ", " +
              std::to_string(s(1)) + ", " + std::to_string(s(2)) +
              "): the point is on the stereo baseline or its frame is degenerate");
  Eigen::Vector4d d;
  d << leftDisplacement, rightDisplacement;
  Deprojection out;
  out.coefficients = svd.solve(d);
  out.displacement = out.coefficients.x() * frame.tangent + out.coefficients.y() * frame.normal +
                     out.coefficients.z() * frame.binormal;
  out.residual = (A * out.coefficients - d).norm();
  out.conditionNumber = s(0) / s(2);
  return out;
}

Deprojection deproject(const StereoRig& rig, const CurveFrame& frame, const Eigen::Vector2d& leftDisplacement,
                       const Eigen::Vector2d& rightDisplacement, double rcond) {
  return deproject(projectStereo(rig, frame), frame, leftDisplacement, rightDisplacement, rcond);
}

ProjectionCamera toProjectionCamera(const View& view) {
  validateIntrinsics(view.camera, "projection camera");
  validatePose(view.pose, true, "projection camera pose");
  ProjectionCamera c;
  const Eigen::Matrix3d& K = view.camera.K;
  c.fx = K(0, 0);
  c.fy = K(1, 1);
  c.cx = K(0, 2);
  c.cy = K(1, 2);
  c.skew = K(0, 1);
  c.distortion = view.camera.distortion;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) c.rotation[3 * i + j] = view.pose.R(i, j);
    c.translation[i] = view.pose.t(i);
  }
  return c;
}

ProjectionParams toProjectionParams(const View& left, const View& right, double rcond) {
  ProjectionParams p;
  p.left = toProjectionCamera(left);
  p.right = toProjectionCamera(right);
  p.rcond = rcond;
  p.validate();
  return p;
}

ProjectionParams toProjectionParams(const StereoRig& rig, double rcond) {
  return toProjectionParams(leftView(rig), rightView(rig), rcond);
}

ReprojectParams toReprojectParams(const StereoRig& rig, float minDisparity) {
  require(!rig.Q.isZero(), ErrorCode::InvalidArgument, "reproject",
          "the rig has no Q matrix: rectify it first (cv::stereoRectify)");
  ReprojectParams p;
  for (int i = 0; i < 4; ++i) {
    for (int j = 0; j < 4; ++j) p.q[4 * i + j] = rig.Q(i, j);
  }
  p.minDisparity = minDisparity;
  p.validate();
  return p;
}

}  // namespace strand::geometry
