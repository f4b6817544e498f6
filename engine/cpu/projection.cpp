#include "cpu/projection.hpp"

#include <algorithm>
#include <cmath>

#include "cpu/cpu_backend.hpp"

namespace strand::cpu {
namespace {

bool finite(float v) {
  return std::fabs(v) <= 3.0e38f;
}  // false for NaN and inf

// Pixel and Jacobian rows of world point X in one view; false when invalid.
bool projectOne(const float* c, float minDepth, const float* X, float* pix, float* ju, float* jv) {
  if (!finite(X[0]) || !finite(X[1]) || !finite(X[2])) return false;
  const float xc = c[0] * X[0] + c[1] * X[1] + c[2] * X[2] + c[9];
  const float yc = c[3] * X[0] + c[4] * X[1] + c[5] * X[2] + c[10];
  const float zc = c[6] * X[0] + c[7] * X[1] + c[8] * X[2] + c[11];
  if (!(zc > minDepth)) return false;
  const float fx = c[12], fy = c[13], cx = c[14], cy = c[15], skew = c[16];
  const float k1 = c[17], k2 = c[18], p1 = c[19], p2 = c[20], k3 = c[21];
  const float iz = 1.0f / zc;
  const float x = xc * iz, y = yc * iz;
  const float x2 = x * x, y2 = y * y, xy = x * y, r2 = x2 + y2;
  const float radial = 1.0f + r2 * (k1 + r2 * (k2 + r2 * k3));
  const float dradial = k1 + r2 * (2.0f * k2 + 3.0f * k3 * r2);  // d radial / d r2
  const float xd = x * radial + 2.0f * p1 * xy + p2 * (r2 + 2.0f * x2);
  const float yd = y * radial + p1 * (r2 + 2.0f * y2) + 2.0f * p2 * xy;
  pix[0] = fx * xd + skew * yd + cx;
  pix[1] = fy * yd + cy;
  // d(xd, yd)/d(x, y); the off-diagonal terms are equal.
  const float dxx = radial + 2.0f * x2 * dradial + 2.0f * p1 * y + 6.0f * p2 * x;
  const float dxy = 2.0f * xy * dradial + 2.0f * p1 * x + 2.0f * p2 * y;
  const float dyy = radial + 2.0f * y2 * dradial + 6.0f * p1 * y + 2.0f * p2 * x;
  // d(u, v)/d(x, y)
  const float a00 = fx * dxx + skew * dxy, a01 = fx * dxy + skew * dyy;
  const float a10 = fy * dxy, a11 = fy * dyy;
  // d(u, v)/d(Xc): d(x, y)/d(Xc) = [1 0 -x; 0 1 -y] / zc
  const float cu[3] = {a00 * iz, a01 * iz, -(a00 * x + a01 * y) * iz};
  const float cv[3] = {a10 * iz, a11 * iz, -(a10 * x + a11 * y) * iz};
  // World frame: J = dU/dXc R.
  for (int j = 0; j < 3; ++j) {
    ju[j] = cu[0] * c[j] + cu[1] * c[3 + j] + cu[2] * c[6 + j];
    jv[j] = cv[0] * c[j] + cv[1] * c[3 + j] + cv[2] * c[6 + j];
  }
  return finite(pix[0] + pix[1] + ju[0] + ju[1] + ju[2] + jv[0] + jv[1] + jv[2]);
}

void apply(const float* ju, const float* jv, const float* d, float* out) {
  out[0] = ju[0] * d[0] + ju[1] * d[1] + ju[2] * d[2];
  out[1] = jv[0] * d[0] + jv[1] * d[1] + jv[2] * d[2];
}

bool finiteFrame(const CurveSamples& s, std::size_t i) {
  for (int k = 0; k < 3; ++k) {
    if (!finite(s.tangents[3 * i + k]) || !finite(s.normals[3 * i + k]) || !finite(s.binormals[3 * i + k])) {
      return false;
    }
  }
  return true;
}

float dot4(const float* a, const float* b) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3];
}
void axpy4(float a, const float* x, float* y) {
  for (int k = 0; k < 4; ++k) y[k] -= a * x[k];
}

}  // namespace

void project(const CurveSamples& s, const float* camera, float minDepth, const ViewOutputs& out) {
  parallelFor(s.count, [&](int b, int e) {
    for (int idx = b; idx < e; ++idx) {
      const auto i = static_cast<std::size_t>(idx);
      float pix[2], ju[3], jv[3], jt[2], jn[2], jb[2];
      bool ok = projectOne(camera, minDepth, s.points + 3 * i, pix, ju, jv) && finiteFrame(s, i);
      if (ok) {
        apply(ju, jv, s.tangents + 3 * i, jt);
        apply(ju, jv, s.normals + 3 * i, jn);
        apply(ju, jv, s.binormals + 3 * i, jb);
        ok = finite(jt[0] + jt[1] + jn[0] + jn[1] + jb[0] + jb[1]);
      }
      if (!ok) {
        std::fill_n(pix, 2, 0.0f), std::fill_n(ju, 3, 0.0f), std::fill_n(jv, 3, 0.0f);
        std::fill_n(jt, 2, 0.0f), std::fill_n(jn, 2, 0.0f), std::fill_n(jb, 2, 0.0f);
      }
      std::copy_n(pix, 2, out.pixel + 2 * i);
      std::copy_n(ju, 3, out.jacobianU + 3 * i);
      std::copy_n(jv, 3, out.jacobianV + 3 * i);
      std::copy_n(jt, 2, out.tangent + 2 * i);
      std::copy_n(jn, 2, out.normal + 2 * i);
      std::copy_n(jb, 2, out.binormal + 2 * i);
      out.valid[i] = ok ? 1.0f : 0.0f;
    }
  });
}

void deproject(const CurveSamples& s, const float* dl, const float* dr, const float* cameras, float minDepth,
               float rcond, const DeprojectOutputs& out) {
  parallelFor(s.count, [&](int b, int e) {
    for (int idx = b; idx < e; ++idx) {
      const auto i = static_cast<std::size_t>(idx);
      float pl[2], pr[2], jl[6], jr[6];
      bool ok =
          projectOne(cameras, minDepth, s.points + 3 * i, pl, jl, jl + 3) &&
          projectOne(cameras + ProjectionParams::kCameraFloats, minDepth, s.points + 3 * i, pr, jr, jr + 3) &&
          finiteFrame(s, i) && finite(dl[2 * i] + dl[2 * i + 1] + dr[2 * i] + dr[2 * i + 1]);
      float coef[3] = {0, 0, 0}, res = 0.0f;
      if (ok) {
        // Columns of A (Eq. 3.16): [J_l e; J_r e] for e = t, n, b.
        const float* basis[3] = {s.tangents + 3 * i, s.normals + 3 * i, s.binormals + 3 * i};
        float a[3][4];
        for (int k = 0; k < 3; ++k) {
          apply(jl, jl + 3, basis[k], a[k]);
          apply(jr, jr + 3, basis[k], a[k] + 2);
        }
        float d[4] = {dl[2 * i], dl[2 * i + 1], dr[2 * i], dr[2 * i + 1]};
        // Modified Gram-Schmidt QR: error grows with cond(A), not cond(A)^2.
        const float scale = std::sqrt(std::max({dot4(a[0], a[0]), dot4(a[1], a[1]), dot4(a[2], a[2])}));
        const float tol = rcond * scale;
        const float r11 = std::sqrt(dot4(a[0], a[0]));
        ok = r11 > tol;
        float r12 = 0, r13 = 0, r22 = 0, r23 = 0, r33 = 0;
        if (ok) {
          for (float& v : a[0]) v /= r11;
          r12 = dot4(a[0], a[1]);
          axpy4(r12, a[0], a[1]);
          r13 = dot4(a[0], a[2]);
          axpy4(r13, a[0], a[2]);
          r22 = std::sqrt(dot4(a[1], a[1]));
          ok = r22 > tol;
        }
        if (ok) {
          for (float& v : a[1]) v /= r22;
          r23 = dot4(a[1], a[2]);
          axpy4(r23, a[1], a[2]);
          r33 = std::sqrt(dot4(a[2], a[2]));
          ok = r33 > tol;
        }
        if (ok) {
          for (float& v : a[2]) v /= r33;
          float z[3];
          for (int k = 0; k < 3; ++k) {
            z[k] = dot4(a[k], d);
            axpy4(z[k], a[k], d);
          }
          res = std::sqrt(dot4(d, d));
          coef[2] = z[2] / r33;
          coef[1] = (z[1] - r23 * coef[2]) / r22;
          coef[0] = (z[0] - r12 * coef[1] - r13 * coef[2]) / r11;
        }
      }
      float disp[3] = {0, 0, 0};
      if (ok) {
        for (int k = 0; k < 3; ++k) {
          disp[k] = coef[0] * s.tangents[3 * i + k] + coef[1] * s.normals[3 * i + k] +
                    coef[2] * s.binormals[3 * i + k];
        }
        ok = finite(disp[0] + disp[1] + disp[2] + res);
      }
      if (!ok) {
        std::fill_n(coef, 3, 0.0f), std::fill_n(disp, 3, 0.0f);
        res = 0.0f;
      }
      std::copy_n(disp, 3, out.displacement + 3 * i);
      std::copy_n(coef, 3, out.coefficients + 3 * i);
      out.residual[i] = res;
      out.valid[i] = ok ? 1.0f : 0.0f;
    }
  });
}

}  // namespace strand::cpu
