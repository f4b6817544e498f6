// Projection and deprojection on a GPU backend: one dispatch per view for
// project, one for deproject; one invocation per sample, 64-wide groups.
#include "gpu/projection.hpp"

#include <cstdint>
#include <vector>

namespace strand::gpu {
namespace {

// The packed cameras, uploaded once per frame (48 floats: too many for the
// 128 bytes of push constants Vulkan guarantees).
Buffer uploadCameras(StageContext& ctx, const ProjectionParams& params) {
  const std::vector<float> packed = params.packed();
  Buffer b = ctx.scratch("cameras", packed.size() * sizeof(float));
  ctx.commands().upload(b, packed.data(), packed.size() * sizeof(float));
  ctx.commands().barrier();
  return b;
}

}  // namespace

const char* viewPrefix(ProjectionView view) {
  return view == ProjectionView::Left ? "left_" : "right_";
}

CurveSampleImages curveSampleImages(const StageContext& ctx) {
  return {ctx.input("points"), ctx.input("tangents"), ctx.input("normals"), ctx.input("binormals")};
}

ViewImages viewImages(const StageContext& ctx, ProjectionView view) {
  const std::string p = viewPrefix(view);
  return {ctx.output(p + "pixel"),   ctx.output(p + "jacobian_u"), ctx.output(p + "jacobian_v"),
          ctx.output(p + "tangent"), ctx.output(p + "normal"),     ctx.output(p + "binormal"),
          ctx.output(p + "valid")};
}

DeprojectImages deprojectImages(const StageContext& ctx) {
  return {ctx.output("displacement"), ctx.output("coefficients"), ctx.output("deprojection_residual"),
          ctx.output("deprojection_valid")};
}

void encodeProject(StageContext& ctx, const ProjectionParams& params) {
  const CurveSampleImages in = curveSampleImages(ctx);
  const Buffer cameras = uploadCameras(ctx, params);
  const int w = in.points.width, h = in.points.height;
  for (ProjectionView view : {ProjectionView::Left, ProjectionView::Right}) {
    const ViewImages out = viewImages(ctx, view);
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
    ctx.commands().dispatch(d);
  }
  ctx.commands().barrier();
}

void encodeDeproject(StageContext& ctx, const ProjectionParams& params) {
  const CurveSampleImages in = curveSampleImages(ctx);
  const DeviceImage& left = ctx.input("left_displacement");
  const DeviceImage& right = ctx.input("right_displacement");
  const DeprojectImages out = deprojectImages(ctx);
  const Buffer cameras = uploadCameras(ctx, params);
  const int w = in.points.width, h = in.points.height;
  Dispatch d{"projection",
             "deproject",
             {in.points.buffer, in.tangents.buffer, in.normals.buffer, in.binormals.buffer, left.buffer,
              right.buffer, cameras, out.displacement.buffer, out.coefficients.buffer, out.residual.buffer,
              out.valid.buffer},
             {ScalarArg::i32(w), ScalarArg::i32(h), ScalarArg::f32(static_cast<float>(params.minDepth)),
              ScalarArg::f32(static_cast<float>(params.rcond))},
             {static_cast<std::uint32_t>(w), static_cast<std::uint32_t>(h)},
             {64, 1}};
  ctx.commands().dispatch(d);
  ctx.commands().barrier();
}

}  // namespace strand::gpu
