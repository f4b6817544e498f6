#version 450
// Projection of curve samples with their (t, n, b) frames into one view, and
// the least-squares deprojection of a pair of 2-D displacements (Jackson
// 2016, Eq. 3.16). Twin of kernels/projection.cl and
// engine/cpu/projection.cpp; the model is in strand/projection.hpp.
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

bool finite1(float v) { return abs(v) <= 3.0e38; }  // false for NaN and inf

vec3 load3(int which, int i) {
  if (which == 0) return vec3(points[3 * i], points[3 * i + 1], points[3 * i + 2]);
  if (which == 1) return vec3(tangents[3 * i], tangents[3 * i + 1], tangents[3 * i + 2]);
  if (which == 2) return vec3(normals[3 * i], normals[3 * i + 1], normals[3 * i + 2]);
  return vec3(binormals[3 * i], binormals[3 * i + 1], binormals[3 * i + 2]);
}

bool finiteFrame(int i) {
  const vec3 t = load3(1, i), n = load3(2, i), b = load3(3, i);
  return finite1(t.x) && finite1(t.y) && finite1(t.z) && finite1(n.x) && finite1(n.y) && finite1(n.z) &&
         finite1(b.x) && finite1(b.y) && finite1(b.z);
}

// Pixel and Jacobian rows of world point X in the view at cam[o]; false when
// invalid.
bool projectOne(int o, float minDepth, vec3 X, out vec2 pix, out vec3 ju, out vec3 jv) {
  pix = vec2(0.0);
  ju = vec3(0.0);
  jv = vec3(0.0);
  if (!finite1(X.x) || !finite1(X.y) || !finite1(X.z)) return false;
  const float xc = cam[o + 0] * X.x + cam[o + 1] * X.y + cam[o + 2] * X.z + cam[o + 9];
  const float yc = cam[o + 3] * X.x + cam[o + 4] * X.y + cam[o + 5] * X.z + cam[o + 10];
  const float zc = cam[o + 6] * X.x + cam[o + 7] * X.y + cam[o + 8] * X.z + cam[o + 11];
  if (!(zc > minDepth)) return false;
  const float fx = cam[o + 12], fy = cam[o + 13], cx = cam[o + 14], cy = cam[o + 15], skew = cam[o + 16];
  const float k1 = cam[o + 17], k2 = cam[o + 18], p1 = cam[o + 19], p2 = cam[o + 20], k3 = cam[o + 21];
  const float iz = 1.0 / zc;
  const float x = xc * iz, y = yc * iz;
  const float x2 = x * x, y2 = y * y, xy = x * y, r2 = x2 + y2;
  const float radial = 1.0 + r2 * (k1 + r2 * (k2 + r2 * k3));
  const float dradial = k1 + r2 * (2.0 * k2 + 3.0 * k3 * r2);
  const float xd = x * radial + 2.0 * p1 * xy + p2 * (r2 + 2.0 * x2);
  const float yd = y * radial + p1 * (r2 + 2.0 * y2) + 2.0 * p2 * xy;
  pix = vec2(fx * xd + skew * yd + cx, fy * yd + cy);
  const float dxx = radial + 2.0 * x2 * dradial + 2.0 * p1 * y + 6.0 * p2 * x;
  const float dxy = 2.0 * xy * dradial + 2.0 * p1 * x + 2.0 * p2 * y;
  const float dyy = radial + 2.0 * y2 * dradial + 6.0 * p1 * y + 2.0 * p2 * x;
  const float a00 = fx * dxx + skew * dxy, a01 = fx * dxy + skew * dyy;
  const float a10 = fy * dxy, a11 = fy * dyy;
  const vec3 cu = vec3(a00 * iz, a01 * iz, -(a00 * x + a01 * y) * iz);
  const vec3 cv = vec3(a10 * iz, a11 * iz, -(a10 * x + a11 * y) * iz);
  for (int j = 0; j < 3; ++j) {
    ju[j] = cu.x * cam[o + j] + cu.y * cam[o + 3 + j] + cu.z * cam[o + 6 + j];
    jv[j] = cv.x * cam[o + j] + cv.y * cam[o + 3 + j] + cv.z * cam[o + 6 + j];
  }
  return finite1(pix.x + pix.y + ju.x + ju.y + ju.z + jv.x + jv.y + jv.z);
}

vec2 apply(vec3 ju, vec3 jv, vec3 d) {
  return vec2(ju.x * d.x + ju.y * d.y + ju.z * d.z, jv.x * d.x + jv.y * d.y + jv.z * d.z);
}

float dot4(vec4 a, vec4 b) { return a.x * b.x + a.y * b.y + a.z * b.z + a.w * b.w; }

void main() {
  const int x = int(gl_GlobalInvocationID.x), y = int(gl_GlobalInvocationID.y);
  if (x >= p.width || y >= p.height) return;
  const int i = y * p.width + x;
  const vec3 X = load3(0, i);
#if defined(ENTRY_PROJECT)
  vec2 pix;
  vec3 ju, jv;
  bool ok = projectOne(p.cameraOffset, p.minDepth, X, pix, ju, jv) && finiteFrame(i);
  vec2 jt = vec2(0.0), jn = vec2(0.0), jb = vec2(0.0);
  if (ok) {
    jt = apply(ju, jv, load3(1, i));
    jn = apply(ju, jv, load3(2, i));
    jb = apply(ju, jv, load3(3, i));
    ok = finite1(jt.x + jt.y + jn.x + jn.y + jb.x + jb.y);
  }
  if (!ok) {
    pix = vec2(0.0);
    ju = vec3(0.0);
    jv = vec3(0.0);
    jt = vec2(0.0);
    jn = vec2(0.0);
    jb = vec2(0.0);
  }
  pixel[2 * i] = pix.x;
  pixel[2 * i + 1] = pix.y;
  for (int k = 0; k < 3; ++k) {
    jacU[3 * i + k] = ju[k];
    jacV[3 * i + k] = jv[k];
  }
  tanOut[2 * i] = jt.x;
  tanOut[2 * i + 1] = jt.y;
  norOut[2 * i] = jn.x;
  norOut[2 * i + 1] = jn.y;
  binOut[2 * i] = jb.x;
  binOut[2 * i + 1] = jb.y;
  valid[i] = ok ? 1.0 : 0.0;
#endif
#if defined(ENTRY_DEPROJECT)
  vec2 pl, pr;
  vec3 lu, lv, ru, rv;
  const vec2 dl = vec2(leftDisp[2 * i], leftDisp[2 * i + 1]);
  const vec2 dr = vec2(rightDisp[2 * i], rightDisp[2 * i + 1]);
  bool ok = projectOne(0, p.minDepth, X, pl, lu, lv);
  ok = projectOne(24, p.minDepth, X, pr, ru, rv) && ok;
  ok = ok && finiteFrame(i) && finite1(dl.x + dl.y + dr.x + dr.y);
  vec3 coef = vec3(0.0), disp = vec3(0.0);
  float res = 0.0;
  if (ok) {
    // Columns of A (Eq. 3.16): [J_l e; J_r e] for e = t, n, b; modified
    // Gram-Schmidt QR, as the cpu reference.
    const vec3 t = load3(1, i), n = load3(2, i), b = load3(3, i);
    vec4 a1 = vec4(apply(lu, lv, t), apply(ru, rv, t));
    vec4 a2 = vec4(apply(lu, lv, n), apply(ru, rv, n));
    vec4 a3 = vec4(apply(lu, lv, b), apply(ru, rv, b));
    vec4 d = vec4(dl, dr);
    const float scale = sqrt(max(dot4(a1, a1), max(dot4(a2, a2), dot4(a3, a3))));
    const float tol = p.rcond * scale;
    const float r11 = sqrt(dot4(a1, a1));
    float r12 = 0.0, r13 = 0.0, r22 = 0.0, r23 = 0.0, r33 = 0.0;
    ok = r11 > tol;
    if (ok) {
      a1 /= r11;
      r12 = dot4(a1, a2);
      a2 -= r12 * a1;
      r13 = dot4(a1, a3);
      a3 -= r13 * a1;
      r22 = sqrt(dot4(a2, a2));
      ok = r22 > tol;
    }
    if (ok) {
      a2 /= r22;
      r23 = dot4(a2, a3);
      a3 -= r23 * a2;
      r33 = sqrt(dot4(a3, a3));
      ok = r33 > tol;
    }
    if (ok) {
      a3 /= r33;
      const float z1 = dot4(a1, d);
      d -= z1 * a1;
      const float z2 = dot4(a2, d);
      d -= z2 * a2;
      const float z3 = dot4(a3, d);
      d -= z3 * a3;
      res = sqrt(dot4(d, d));
      coef.z = z3 / r33;
      coef.y = (z2 - r23 * coef.z) / r22;
      coef.x = (z1 - r12 * coef.y - r13 * coef.z) / r11;
      disp = coef.x * t + coef.y * n + coef.z * b;
      ok = finite1(disp.x + disp.y + disp.z + res);
    }
  }
  if (!ok) {
    coef = vec3(0.0);
    disp = vec3(0.0);
    res = 0.0;
  }
  for (int k = 0; k < 3; ++k) {
    displacement[3 * i + k] = disp[k];
    coefficients[3 * i + k] = coef[k];
  }
  residual[i] = res;
  valid[i] = ok ? 1.0 : 0.0;
#endif
}
