// The project and deproject stages on a GPU backend (vulkan and opencl share
// these sequences). Samples are a width x height frame of DeviceImages.
#pragma once

#include <string>

#include "strand/backend.hpp"
#include "strand/projection.hpp"
#include "strand/stage.hpp"

namespace strand::gpu {

struct CurveSampleImages {
  DeviceImage points, tangents, normals, binormals;  // 3 ch each
};

struct ViewImages {
  DeviceImage pixel, jacobianU, jacobianV, tangent, normal, binormal, valid;
};

struct DeprojectImages {
  DeviceImage displacement, coefficients, residual, valid;
};

// The ports of the two stages ("left_" / "right_" prefix the view's outputs).
const char* viewPrefix(ProjectionView view);
CurveSampleImages curveSampleImages(const StageContext& ctx);
ViewImages viewImages(const StageContext& ctx, ProjectionView view);
DeprojectImages deprojectImages(const StageContext& ctx);

// Upload the packed cameras, then one dispatch per view (project) or one
// dispatch (deproject).
void encodeProject(StageContext& ctx, const ProjectionParams& params);
void encodeDeproject(StageContext& ctx, const ProjectionParams& params);

}  // namespace strand::gpu
