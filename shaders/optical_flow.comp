#version 450
#extension GL_GOOGLE_include_directive : require
// Brox et al. 2004 optical flow: the passes of engine/cpu/optical_flow.cpp
// (the reference), with the same arithmetic in the same order. Twin of
// kernels/optical_flow.cl; engine/gpu/optical_flow.cpp records the sequence.
// Per-pixel math in shaders/optical_flow_math.glsl.
// entries: blur_rows blur_cols downsample gradient hessian warp robust smoothness sor update upsample pack
//
// Layouts: images are w*h floats, row-major. Multi-plane buffers hold their
// planes back to back with a stride of n = w*h of the current level:
//   flow, dflow: u | v
//   grad1: I1x | I1y;  grad2: I2x | I2y | I2xx | I2xy | I2yy
//   terms: Iz | Ix | Iy | Ixx | Ixy | Iyy | Ixz | Iyz
//   coef:  D1 | D2 | A12 | B1 | B2 | psiS | wE | wS
// `mirror` (int): 0 clamps to the edge pixel, 1 reflects about it.

layout(local_size_x_id = 0, local_size_y_id = 1) in;

#include "optical_flow_math.glsl"

#define SAMPLE(buf, base, t) lerp2(t, buf[(base) + t.i00], buf[(base) + t.i01], buf[(base) + t.i10], buf[(base) + t.i11])

#if defined(ENTRY_BLUR_ROWS) || defined(ENTRY_BLUR_COLS)
// src (w*h) -> dst (w*h): dst = sum_k taps[k] src(x + k - r) along x (rows)
// or y (cols).
layout(std430, set = 0, binding = 0) readonly buffer Src { float src[]; };
layout(std430, set = 0, binding = 1) readonly buffer Taps { float taps[]; };
layout(std430, set = 0, binding = 2) writeonly buffer Dst { float dst[]; };
layout(push_constant) uniform Params {
  int width;
  int height;
  int radius;
  int mirror;
} p;

void main() {
  const int x = int(gl_GlobalInvocationID.x), y = int(gl_GlobalInvocationID.y);
  if (x >= p.width || y >= p.height) return;
  float acc = 0.0;
  for (int k = 0; k <= 2 * p.radius; ++k) {
#if defined(ENTRY_BLUR_ROWS)
    acc += taps[k] * src[y * p.width + borderIndex(x + k - p.radius, p.width, p.mirror)];
#else
    acc += taps[k] * src[borderIndex(y + k - p.radius, p.height, p.mirror) * p.width + x];
#endif
  }
  dst[y * p.width + x] = acc;
}
#endif

#if defined(ENTRY_DOWNSAMPLE)
// src (ws*hs, blurred) -> dst (wd*hd): bilinear at the smaller pixels' centres.
layout(std430, set = 0, binding = 0) readonly buffer Src { float src[]; };
layout(std430, set = 0, binding = 1) writeonly buffer Dst { float dst[]; };
layout(push_constant) uniform Params {
  int ws;
  int hs;
  int wd;
  int hd;
} p;

void main() {
  const int x = int(gl_GlobalInvocationID.x), y = int(gl_GlobalInvocationID.y);
  if (x >= p.wd || y >= p.hd) return;
  const float sx = float(p.ws) / float(p.wd), sy = float(p.hs) / float(p.hd);
  const float cy = resampleCoord(y, sy, p.hs);
  const float cx = resampleCoord(x, sx, p.ws);
  const Tap t = bilinearTap(p.ws, p.hs, cx, cy);
  dst[y * p.wd + x] = SAMPLE(src, 0, t);
}
#endif

#if defined(ENTRY_GRADIENT)
// src (w*h) -> dst (dx | dy), 5-point stencil.
layout(std430, set = 0, binding = 0) readonly buffer Src { float src[]; };
layout(std430, set = 0, binding = 1) writeonly buffer Dst { float dst[]; };
layout(push_constant) uniform Params {
  int width;
  int height;
  int mirror;
} p;

void main() {
  const int x = int(gl_GlobalInvocationID.x), y = int(gl_GlobalInvocationID.y);
  const int w = p.width, h = p.height;
  if (x >= w || y >= h) return;
  const int i = y * w + x, r = y * w;
  dst[i] = stencil5(src[r + borderIndex(x - 2, w, p.mirror)], src[r + borderIndex(x - 1, w, p.mirror)],
                    src[r + borderIndex(x + 1, w, p.mirror)], src[r + borderIndex(x + 2, w, p.mirror)]);
  dst[w * h + i] = stencil5(src[borderIndex(y - 2, h, p.mirror) * w + x], src[borderIndex(y - 1, h, p.mirror) * w + x],
                            src[borderIndex(y + 1, h, p.mirror) * w + x], src[borderIndex(y + 2, h, p.mirror) * w + x]);
}
#endif

#if defined(ENTRY_HESSIAN)
// grad2 planes 0, 1 (I2x, I2y) -> planes 2, 3, 4: Dx(I2x), Dy(I2x), Dy(I2y).
layout(std430, set = 0, binding = 0) buffer Grad { float g[]; };
layout(push_constant) uniform Params {
  int width;
  int height;
  int mirror;
} p;

void main() {
  const int x = int(gl_GlobalInvocationID.x), y = int(gl_GlobalInvocationID.y);
  const int w = p.width, h = p.height, n = w * h;
  if (x >= w || y >= h) return;
  const int i = y * w + x, o = y * w;
  const int om2 = borderIndex(y - 2, h, p.mirror) * w, om1 = borderIndex(y - 1, h, p.mirror) * w;
  const int op1 = borderIndex(y + 1, h, p.mirror) * w, op2 = borderIndex(y + 2, h, p.mirror) * w;
  g[2 * n + i] = stencil5(g[o + borderIndex(x - 2, w, p.mirror)], g[o + borderIndex(x - 1, w, p.mirror)],
                          g[o + borderIndex(x + 1, w, p.mirror)], g[o + borderIndex(x + 2, w, p.mirror)]);
  g[3 * n + i] = stencil5(g[om2 + x], g[om1 + x], g[op1 + x], g[op2 + x]);
  g[4 * n + i] = stencil5(g[n + om2 + x], g[n + om1 + x], g[n + op1 + x], g[n + op2 + x]);
}
#endif

#if defined(ENTRY_WARP)
// I2 and its derivatives at x + w (bilinear) minus I1's -> terms.
layout(std430, set = 0, binding = 0) readonly buffer I1 { float i1[]; };
layout(std430, set = 0, binding = 1) readonly buffer I2 { float i2[]; };
layout(std430, set = 0, binding = 2) readonly buffer Grad1 { float grad1[]; };
layout(std430, set = 0, binding = 3) readonly buffer Grad2 { float grad2[]; };
layout(std430, set = 0, binding = 4) readonly buffer Flow { float flow[]; };
layout(std430, set = 0, binding = 5) writeonly buffer Terms { float terms[]; };
layout(push_constant) uniform Params {
  int width;
  int height;
} p;

void main() {
  const int x = int(gl_GlobalInvocationID.x), y = int(gl_GlobalInvocationID.y);
  const int w = p.width, h = p.height, n = w * h;
  if (x >= w || y >= h) return;
  const int i = y * w + x;
  const float cx = float(x) + flow[i];
  const float cy = float(y) + flow[n + i];
  if (!(cx >= 0.0 && cy >= 0.0 && cx <= float(w - 1) && cy <= float(h - 1))) {
    // Warped out of frame 2: no data term here.
    for (int k = 0; k < 8; ++k) terms[k * n + i] = 0.0;
    return;
  }
  const Tap t = bilinearTap(w, h, cx, cy);
  const float i2x = SAMPLE(grad2, 0, t);
  const float i2y = SAMPLE(grad2, n, t);
  terms[i] = SAMPLE(i2, 0, t) - i1[i];
  terms[n + i] = i2x;
  terms[2 * n + i] = i2y;
  terms[3 * n + i] = SAMPLE(grad2, 2 * n, t);
  terms[4 * n + i] = SAMPLE(grad2, 3 * n, t);
  terms[5 * n + i] = SAMPLE(grad2, 4 * n, t);
  terms[6 * n + i] = i2x - grad1[i];
  terms[7 * n + i] = i2y - grad1[n + i];
}
#endif

#if defined(ENTRY_ROBUST)
// Psi' of the data term at the current increment and the data part of the
// 2x2 system; Psi' of the smoothness term from central differences.
layout(std430, set = 0, binding = 0) readonly buffer Terms { float terms[]; };
layout(std430, set = 0, binding = 1) readonly buffer Flow { float flow[]; };
layout(std430, set = 0, binding = 2) readonly buffer DFlow { float dflow[]; };
layout(std430, set = 0, binding = 3) writeonly buffer Coef { float coef[]; };
layout(push_constant) uniform Params {
  int width;
  int height;
  float gamma;
  float eps2;
  int mirror;
} p;

void main() {
  const int x = int(gl_GlobalInvocationID.x), y = int(gl_GlobalInvocationID.y);
  const int w = p.width, h = p.height, n = w * h;
  if (x >= w || y >= h) return;
  const int i = y * w + x;
  const float iz = terms[i], ix = terms[n + i], iy = terms[2 * n + i];
  const float ixx = terms[3 * n + i], ixy = terms[4 * n + i], iyy = terms[5 * n + i];
  const float ixz = terms[6 * n + i], iyz = terms[7 * n + i];
  const DataTerm dt =
      robustData(iz, ix, iy, ixx, ixy, iyy, ixz, iyz, dflow[i], dflow[n + i], p.gamma, p.eps2);
  coef[i] = dt.d1;
  coef[n + i] = dt.d2;
  coef[2 * n + i] = dt.a12;
  coef[3 * n + i] = dt.b1;
  coef[4 * n + i] = dt.b2;

  const int ro = y * w;
  const int e = ro + borderIndex(x + 1, w, p.mirror), wi = ro + borderIndex(x - 1, w, p.mirror);
  const int s = borderIndex(y + 1, h, p.mirror) * w + x, no = borderIndex(y - 1, h, p.mirror) * w + x;
  const float ux = 0.5 * ((flow[e] + dflow[e]) - (flow[wi] + dflow[wi]));
  const float uy = 0.5 * ((flow[s] + dflow[s]) - (flow[no] + dflow[no]));
  const float vx = 0.5 * ((flow[n + e] + dflow[n + e]) - (flow[n + wi] + dflow[n + wi]));
  const float vy = 0.5 * ((flow[n + s] + dflow[n + s]) - (flow[n + no] + dflow[n + no]));
  coef[5 * n + i] = psiSmooth(ux, uy, vx, vy, p.eps2);
}
#endif

#if defined(ENTRY_SMOOTHNESS)
// Edge weights alpha (psi_i + psi_j) / 2 (0 across the border), the
// divergence of the current flow into B1, B2, and 1 / diagonal into D1, D2.
layout(std430, set = 0, binding = 0) readonly buffer Flow { float flow[]; };
layout(std430, set = 0, binding = 1) buffer Coef { float coef[]; };
layout(push_constant) uniform Params {
  int width;
  int height;
  float alpha;
} p;

void main() {
  const int x = int(gl_GlobalInvocationID.x), y = int(gl_GlobalInvocationID.y);
  const int w = p.width, h = p.height, n = w * h;
  if (x >= w || y >= h) return;
  const int i = y * w + x, ps = 5 * n;
  const float we = x + 1 < w ? edgeWeight(p.alpha, coef[ps + i], coef[ps + i + 1]) : 0.0;
  const float ww = x > 0 ? edgeWeight(p.alpha, coef[ps + i - 1], coef[ps + i]) : 0.0;
  const float ws = y + 1 < h ? edgeWeight(p.alpha, coef[ps + i], coef[ps + i + w]) : 0.0;
  const float wn = y > 0 ? edgeWeight(p.alpha, coef[ps + i - w], coef[ps + i]) : 0.0;
  const int e = x + 1 < w ? i + 1 : i, wi = x > 0 ? i - 1 : i;
  const int s = y + 1 < h ? i + w : i, no = y > 0 ? i - w : i;
  const float divU = we * (flow[e] - flow[i]) + ww * (flow[wi] - flow[i]) + ws * (flow[s] - flow[i]) +
                     wn * (flow[no] - flow[i]);
  const float divV = we * (flow[n + e] - flow[n + i]) + ww * (flow[n + wi] - flow[n + i]) +
                     ws * (flow[n + s] - flow[n + i]) + wn * (flow[n + no] - flow[n + i]);
  const float sum = we + ww + ws + wn;
  coef[6 * n + i] = we;
  coef[7 * n + i] = ws;
  coef[3 * n + i] += divU;
  coef[4 * n + i] += divV;
  coef[i] = 1.0 / (coef[i] + sum);
  coef[n + i] = 1.0 / (coef[n + i] + sum);
}
#endif

#if defined(ENTRY_SOR)
// One red-black half-sweep: the pixels with (x + y) % 2 == parity, whose
// neighbours all have the other colour. Global size ((w + 1) / 2, h).
layout(std430, set = 0, binding = 0) readonly buffer Coef { float coef[]; };
layout(std430, set = 0, binding = 1) buffer DFlow { float dflow[]; };
layout(push_constant) uniform Params {
  int width;
  int height;
  float omega;
  int parity;
} p;

void main() {
  const int y = int(gl_GlobalInvocationID.y);
  const int x = 2 * int(gl_GlobalInvocationID.x) + ((y + p.parity) & 1);
  const int w = p.width, h = p.height, n = w * h;
  if (x >= w || y >= h) return;
  const int i = y * w + x;
  const int e = x + 1 < w ? i + 1 : i, wi = x > 0 ? i - 1 : i;
  const int s = y + 1 < h ? i + w : i, no = y > 0 ? i - w : i;
  const float wE = coef[6 * n + i], wW = x > 0 ? coef[6 * n + i - 1] : 0.0;
  const float wS = coef[7 * n + i], wN = y > 0 ? coef[7 * n + i - w] : 0.0;
  const float su = wE * dflow[e] + wW * dflow[wi] + wS * dflow[s] + wN * dflow[no];
  const float sv = wE * dflow[n + e] + wW * dflow[n + wi] + wS * dflow[n + s] + wN * dflow[n + no];
  const float a12 = coef[2 * n + i];
  const float u1 = sorRelax(dflow[i], p.omega, coef[3 * n + i] - a12 * dflow[n + i] + su, coef[i]);
  dflow[i] = u1;
  dflow[n + i] = sorRelax(dflow[n + i], p.omega, coef[4 * n + i] - a12 * u1 + sv, coef[n + i]);
}
#endif

#if defined(ENTRY_UPDATE)
// flow += dflow (both planes).
layout(std430, set = 0, binding = 0) buffer Flow { float flow[]; };
layout(std430, set = 0, binding = 1) readonly buffer DFlow { float dflow[]; };
layout(push_constant) uniform Params {
  int width;
  int height;
} p;

void main() {
  const int x = int(gl_GlobalInvocationID.x), y = int(gl_GlobalInvocationID.y);
  if (x >= p.width || y >= p.height) return;
  const int i = y * p.width + x, n = p.width * p.height;
  flow[i] += dflow[i];
  flow[n + i] += dflow[n + i];
}
#endif

#if defined(ENTRY_UPSAMPLE)
// Coarse flow (wc*hc, 2 planes) -> fine flow (wf*hf, 2 planes): bilinear,
// scaled by the size ratio per axis.
layout(std430, set = 0, binding = 0) readonly buffer Coarse { float coarse[]; };
layout(std430, set = 0, binding = 1) writeonly buffer Fine { float fine[]; };
layout(push_constant) uniform Params {
  int wc;
  int hc;
  int wf;
  int hf;
} p;

void main() {
  const int x = int(gl_GlobalInvocationID.x), y = int(gl_GlobalInvocationID.y);
  if (x >= p.wf || y >= p.hf) return;
  const float sx = float(p.wc) / float(p.wf), sy = float(p.hc) / float(p.hf);
  const float gx = float(p.wf) / float(p.wc), gy = float(p.hf) / float(p.hc);
  const float cy = resampleCoord(y, sy, p.hc);
  const float cx = resampleCoord(x, sx, p.wc);
  const Tap t = bilinearTap(p.wc, p.hc, cx, cy);
  const int i = y * p.wf + x;
  fine[i] = SAMPLE(coarse, 0, t) * gx;
  fine[p.wf * p.hf + i] = SAMPLE(coarse, p.wc * p.hc, t) * gy;
}
#endif

#if defined(ENTRY_PACK)
// Planar u | v -> interleaved 2-channel output.
layout(std430, set = 0, binding = 0) readonly buffer Flow { float flow[]; };
layout(std430, set = 0, binding = 1) writeonly buffer Out { float outFlow[]; };
layout(push_constant) uniform Params {
  int width;
  int height;
} p;

void main() {
  const int x = int(gl_GlobalInvocationID.x), y = int(gl_GlobalInvocationID.y);
  if (x >= p.width || y >= p.height) return;
  const int i = y * p.width + x, n = p.width * p.height;
  outFlow[2 * i] = flow[i];
  outFlow[2 * i + 1] = flow[n + i];
}
#endif
