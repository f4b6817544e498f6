#version 450
#extension GL_GOOGLE_include_directive : require
// Projection of curve samples with their (t, n, b) frames into one view, and
// the least-squares deprojection of a pair of 2-D displacements (Jackson
// 2016, Eq. 3.16). Twin of kernels/projection.cl and
// engine/cpu/projection.cpp; the model is in strand/projection.hpp. The
// per-sample math is in shaders/projection_math.glsl.
// entries: project deproject
//
// One invocation per sample of a width x height frame (sample i = y*width+x).
// cameras: ProjectionParams::packed(), 24 floats per view.
// project: buffers 0 points, 1 tangents, 2 normals, 3 binormals (3 floats
//   each), 4 cameras, 5 pixel (2), 6 jacobianU (3), 7 jacobianV (3),
//   8 tangent (2), 9 normal (2), 10 binormal (2), 11 valid (1);
//   scalars: int width, height, cameraOffset; float minDepth
// deproject: buffers 0..3 as project, 4 leftDisplacement (2),
//   5 rightDisplacement (2), 6 cameras, 7 displacement (3),
//   8 coefficients (3), 9 residual (1), 10 valid (1);
//   scalars: int width, height; float minDepth, rcond

layout(local_size_x_id = 0, local_size_y_id = 1) in;

#include "projection_math.glsl"

layout(std430, set = 0, binding = 0) readonly buffer Points { float points[]; };
layout(std430, set = 0, binding = 1) readonly buffer Tangents { float tangents[]; };
layout(std430, set = 0, binding = 2) readonly buffer Normals { float normals[]; };
layout(std430, set = 0, binding = 3) readonly buffer Binormals { float binormals[]; };

#if defined(ENTRY_PROJECT)
layout(std430, set = 0, binding = 4) readonly buffer Cameras { float cam[]; };
layout(std430, set = 0, binding = 5) writeonly buffer Pixel { float pixel[]; };
layout(std430, set = 0, binding = 6) writeonly buffer JacU { float jacU[]; };
layout(std430, set = 0, binding = 7) writeonly buffer JacV { float jacV[]; };
layout(std430, set = 0, binding = 8) writeonly buffer TanOut { float tanOut[]; };
layout(std430, set = 0, binding = 9) writeonly buffer NorOut { float norOut[]; };
layout(std430, set = 0, binding = 10) writeonly buffer BinOut { float binOut[]; };
layout(std430, set = 0, binding = 11) writeonly buffer Valid { float valid[]; };
layout(push_constant) uniform Params {
  int width;
  int height;
  int cameraOffset;
  float minDepth;
} p;
#endif

#if defined(ENTRY_DEPROJECT)
layout(std430, set = 0, binding = 4) readonly buffer LeftDisp { float leftDisp[]; };
layout(std430, set = 0, binding = 5) readonly buffer RightDisp { float rightDisp[]; };
layout(std430, set = 0, binding = 6) readonly buffer Cameras { float cam[]; };
layout(std430, set = 0, binding = 7) writeonly buffer Displacement { float displacement[]; };
layout(std430, set = 0, binding = 8) writeonly buffer Coefficients { float coefficients[]; };
layout(std430, set = 0, binding = 9) writeonly buffer Residual { float residual[]; };
layout(std430, set = 0, binding = 10) writeonly buffer Valid { float valid[]; };
layout(push_constant) uniform Params {
  int width;
  int height;
  float minDepth;
  float rcond;
} p;
#endif

vec3 load3(int which, int i) {
  if (which == 0) return vec3(points[3 * i], points[3 * i + 1], points[3 * i + 2]);
  if (which == 1) return vec3(tangents[3 * i], tangents[3 * i + 1], tangents[3 * i + 2]);
  if (which == 2) return vec3(normals[3 * i], normals[3 * i + 1], normals[3 * i + 2]);
  return vec3(binormals[3 * i], binormals[3 * i + 1], binormals[3 * i + 2]);
}

// The view at cam[o].
void loadCamera(int o, out float c[CAMERA_FLOATS]) {
  for (int k = 0; k < CAMERA_FLOATS; ++k) c[k] = cam[o + k];
}

void main() {
  const int x = int(gl_GlobalInvocationID.x), y = int(gl_GlobalInvocationID.y);
  if (x >= p.width || y >= p.height) return;
  const int i = y * p.width + x;
  const vec3 X = load3(0, i), t = load3(1, i), n = load3(2, i), b = load3(3, i);
#if defined(ENTRY_PROJECT)
  float c[CAMERA_FLOATS];
  loadCamera(p.cameraOffset, c);
  const SampleProjection r = projectSample(c, p.minDepth, X, t, n, b);
  pixel[2 * i] = r.pix.x;
  pixel[2 * i + 1] = r.pix.y;
  for (int k = 0; k < 3; ++k) {
    jacU[3 * i + k] = r.ju[k];
    jacV[3 * i + k] = r.jv[k];
  }
  tanOut[2 * i] = r.jt.x;
  tanOut[2 * i + 1] = r.jt.y;
  norOut[2 * i] = r.jn.x;
  norOut[2 * i + 1] = r.jn.y;
  binOut[2 * i] = r.jb.x;
  binOut[2 * i + 1] = r.jb.y;
  valid[i] = r.ok ? 1.0 : 0.0;
#endif
#if defined(ENTRY_DEPROJECT)
  float cl[CAMERA_FLOATS], cr[CAMERA_FLOATS];
  loadCamera(0, cl);
  loadCamera(CAMERA_FLOATS, cr);
  const vec2 dl = vec2(leftDisp[2 * i], leftDisp[2 * i + 1]);
  const vec2 dr = vec2(rightDisp[2 * i], rightDisp[2 * i + 1]);
  const Deprojection r = deprojectSample(cl, cr, p.minDepth, p.rcond, X, t, n, b, dl, dr);
  for (int k = 0; k < 3; ++k) {
    displacement[3 * i + k] = r.disp[k];
    coefficients[3 * i + k] = r.coef[k];
  }
  residual[i] = r.res;
  valid[i] = r.ok ? 1.0 : 0.0;
#endif
}
