// cpu implementation of the project and deproject stages, in float like the
// GPU kernels (same formulas and order as shaders/projection.comp). The
// double-precision reference is strand/geometry/projection.hpp.
#pragma once

#include "strand/projection.hpp"

namespace strand::cpu {

// count samples, 3 floats each (x, y, z).
struct CurveSamples {
  const float* points;
  const float* tangents;
  const float* normals;
  const float* binormals;
  int count;
};

struct ViewOutputs {
  float* pixel;      // 2 per sample
  float* jacobianU;  // 3: du/dX
  float* jacobianV;  // 3: dv/dX
  float* tangent;    // 2: J t
  float* normal;     // 2: J n
  float* binormal;   // 2: J b
  float* valid;      // 1: 1 or 0
};

struct DeprojectOutputs {
  float* displacement;  // 3
  float* coefficients;  // 3: alpha beta gamma
  float* residual;      // 1
  float* valid;         // 1
};

// camera: the 24 floats of one view in ProjectionParams::packed().
void project(const CurveSamples& samples, const float* camera, float minDepth, const ViewOutputs& out);

// cameras: all 48 floats of ProjectionParams::packed(); displacements 2 per
// sample (pixels) in each view.
void deproject(const CurveSamples& samples, const float* leftDisplacement, const float* rightDisplacement,
               const float* cameras, float minDepth, float rcond, const DeprojectOutputs& out);

}  // namespace strand::cpu
