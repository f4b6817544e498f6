// Projection and deprojection on a GPU backend: one dispatch per view for
// project, one for deproject; one invocation per sample, 64-wide groups.
#include "gpu/projection.hpp"

#include <cstdint>

namespace strand::gpu {

void encodeProject(CommandList& cmd, const CurveSampleImages& in, const Buffer& cameras, ProjectionView view,
                   const ProjectionParams& params, const ViewImages& out) {
  const int w = in.points.width, h = in.points.height;
  const int offset = view == ProjectionView::Left ? 0 : ProjectionParams::kCameraFloats;
  Dispatch d{"projection",
             "project",
             {in.points.buffer, in.tangents.buffer, in.normals.buffer, in.binormals.buffer, cameras,
              out.pixel.buffer, out.jacobianU.buffer, out.jacobianV.buffer, out.tangent.buffer,
              out.normal.buffer, out.binormal.buffer, out.valid.buffer},
             {ScalarArg::i32(w), ScalarArg::i32(h), ScalarArg::i32(offset),
              ScalarArg::f32(static_cast<float>(params.minDepth))},
             {static_cast<std::uint32_t>(w), static_cast<std::uint32_t>(h)},
             {64, 1}};
  cmd.dispatch(d);
}

void encodeDeproject(CommandList& cmd, const CurveSampleImages& in, const DeviceImage& leftDisplacement,
                     const DeviceImage& rightDisplacement, const Buffer& cameras,
                     const ProjectionParams& params, const DeprojectImages& out) {
  const int w = in.points.width, h = in.points.height;
  Dispatch d{"projection",
             "deproject",
             {in.points.buffer, in.tangents.buffer, in.normals.buffer, in.binormals.buffer,
              leftDisplacement.buffer, rightDisplacement.buffer, cameras, out.displacement.buffer,
              out.coefficients.buffer, out.residual.buffer, out.valid.buffer},
             {ScalarArg::i32(w), ScalarArg::i32(h), ScalarArg::f32(static_cast<float>(params.minDepth)),
              ScalarArg::f32(static_cast<float>(params.rcond))},
             {static_cast<std::uint32_t>(w), static_cast<std::uint32_t>(h)},
             {64, 1}};
  cmd.dispatch(d);
}

}  // namespace strand::gpu
