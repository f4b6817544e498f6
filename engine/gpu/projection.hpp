// The project and deproject stages on a GPU backend (vulkan and opencl share
// these sequences). Samples are a width x height frame of DeviceImages.
#pragma once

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

// cameras holds ProjectionParams::packed() (48 floats), already uploaded.
void encodeProject(CommandList& cmd, const CurveSampleImages& in, const Buffer& cameras, ProjectionView view,
                   const ProjectionParams& params, const ViewImages& out);
void encodeDeproject(CommandList& cmd, const CurveSampleImages& in, const DeviceImage& leftDisplacement,
                     const DeviceImage& rightDisplacement, const Buffer& cameras,
                     const ProjectionParams& params, const DeprojectImages& out);

}  // namespace strand::gpu
