// Brox et al. 2004 optical flow: the passes of engine/cpu/optical_flow.cpp
// (the reference), with the same arithmetic in the same order. Twin of
// shaders/optical_flow.comp (which documents the buffer layouts);
// engine/gpu/optical_flow.cpp records the sequence. Per-pixel math in
// shaders/optical_flow_math.glsl.
// entries: blur_rows blur_cols downsample gradient hessian warp robust smoothness sor update upsample pack

#include "common.clh"
#include "optical_flow_math.glsl"

inline float sample(__global const float* p, Tap t) {
  return lerp2(t, p[t.i00], p[t.i01], p[t.i10], p[t.i11]);
}

KERNEL void optical_flow_blur_rows(__global const float* src, __global const float* taps, __global float* dst,
                                   int width, int height, int radius, int mirror) {
  const int x = get_global_id(0), y = get_global_id(1);
  if (x >= width || y >= height) return;
  float acc = 0.0f;
  for (int k = 0; k <= 2 * radius; ++k) acc += taps[k] * src[y * width + borderIndex(x + k - radius, width, mirror)];
  dst[y * width + x] = acc;
}

KERNEL void optical_flow_blur_cols(__global const float* src, __global const float* taps, __global float* dst,
                                   int width, int height, int radius, int mirror) {
  const int x = get_global_id(0), y = get_global_id(1);
  if (x >= width || y >= height) return;
  float acc = 0.0f;
  for (int k = 0; k <= 2 * radius; ++k) acc += taps[k] * src[borderIndex(y + k - radius, height, mirror) * width + x];
  dst[y * width + x] = acc;
}

KERNEL void optical_flow_downsample(__global const float* src, __global float* dst, int ws, int hs, int wd, int hd) {
  const int x = get_global_id(0), y = get_global_id(1);
  if (x >= wd || y >= hd) return;
  const float sx = (float)ws / (float)wd, sy = (float)hs / (float)hd;
  const float cy = resampleCoord(y, sy, hs);
  const float cx = resampleCoord(x, sx, ws);
  dst[y * wd + x] = sample(src, bilinearTap(ws, hs, cx, cy));
}

KERNEL void optical_flow_gradient(__global const float* src, __global float* dst, int width, int height, int mirror) {
  const int x = get_global_id(0), y = get_global_id(1);
  const int w = width, h = height;
  if (x >= w || y >= h) return;
  const int i = y * w + x, r = y * w;
  dst[i] = stencil5(src[r + borderIndex(x - 2, w, mirror)], src[r + borderIndex(x - 1, w, mirror)],
                    src[r + borderIndex(x + 1, w, mirror)], src[r + borderIndex(x + 2, w, mirror)]);
  dst[w * h + i] = stencil5(src[borderIndex(y - 2, h, mirror) * w + x], src[borderIndex(y - 1, h, mirror) * w + x],
                            src[borderIndex(y + 1, h, mirror) * w + x], src[borderIndex(y + 2, h, mirror) * w + x]);
}

KERNEL void optical_flow_hessian(__global float* g, int width, int height, int mirror) {
  const int x = get_global_id(0), y = get_global_id(1);
  const int w = width, h = height, n = w * h;
  if (x >= w || y >= h) return;
  const int i = y * w + x, o = y * w;
  const int om2 = borderIndex(y - 2, h, mirror) * w, om1 = borderIndex(y - 1, h, mirror) * w;
  const int op1 = borderIndex(y + 1, h, mirror) * w, op2 = borderIndex(y + 2, h, mirror) * w;
  g[2 * n + i] = stencil5(g[o + borderIndex(x - 2, w, mirror)], g[o + borderIndex(x - 1, w, mirror)],
                          g[o + borderIndex(x + 1, w, mirror)], g[o + borderIndex(x + 2, w, mirror)]);
  g[3 * n + i] = stencil5(g[om2 + x], g[om1 + x], g[op1 + x], g[op2 + x]);
  g[4 * n + i] = stencil5(g[n + om2 + x], g[n + om1 + x], g[n + op1 + x], g[n + op2 + x]);
}

KERNEL void optical_flow_warp(__global const float* i1, __global const float* i2, __global const float* grad1,
                              __global const float* grad2, __global const float* flow, __global float* terms,
                              int width, int height) {
  const int x = get_global_id(0), y = get_global_id(1);
  const int w = width, h = height, n = w * h;
  if (x >= w || y >= h) return;
  const int i = y * w + x;
  const float cx = (float)x + flow[i];
  const float cy = (float)y + flow[n + i];
  if (!(cx >= 0.0f && cy >= 0.0f && cx <= (float)(w - 1) && cy <= (float)(h - 1))) {
    // Warped out of frame 2: no data term here.
    for (int k = 0; k < 8; ++k) terms[k * n + i] = 0.0f;
    return;
  }
  const Tap t = bilinearTap(w, h, cx, cy);
  const float i2x = sample(grad2, t);
  const float i2y = sample(grad2 + n, t);
  terms[i] = sample(i2, t) - i1[i];
  terms[n + i] = i2x;
  terms[2 * n + i] = i2y;
  terms[3 * n + i] = sample(grad2 + 2 * n, t);
  terms[4 * n + i] = sample(grad2 + 3 * n, t);
  terms[5 * n + i] = sample(grad2 + 4 * n, t);
  terms[6 * n + i] = i2x - grad1[i];
  terms[7 * n + i] = i2y - grad1[n + i];
}

KERNEL void optical_flow_robust(__global const float* terms, __global const float* flow, __global const float* dflow,
                                __global float* coef, int width, int height, float gamma, float eps2, int mirror) {
  const int x = get_global_id(0), y = get_global_id(1);
  const int w = width, h = height, n = w * h;
  if (x >= w || y >= h) return;
  const int i = y * w + x;
  const float iz = terms[i], ix = terms[n + i], iy = terms[2 * n + i];
  const float ixx = terms[3 * n + i], ixy = terms[4 * n + i], iyy = terms[5 * n + i];
  const float ixz = terms[6 * n + i], iyz = terms[7 * n + i];
  const DataTerm dt = robustData(iz, ix, iy, ixx, ixy, iyy, ixz, iyz, dflow[i], dflow[n + i], gamma, eps2);
  coef[i] = dt.d1;
  coef[n + i] = dt.d2;
  coef[2 * n + i] = dt.a12;
  coef[3 * n + i] = dt.b1;
  coef[4 * n + i] = dt.b2;

  const int ro = y * w;
  const int e = ro + borderIndex(x + 1, w, mirror), wi = ro + borderIndex(x - 1, w, mirror);
  const int s = borderIndex(y + 1, h, mirror) * w + x, no = borderIndex(y - 1, h, mirror) * w + x;
  const float ux = 0.5f * ((flow[e] + dflow[e]) - (flow[wi] + dflow[wi]));
  const float uy = 0.5f * ((flow[s] + dflow[s]) - (flow[no] + dflow[no]));
  const float vx = 0.5f * ((flow[n + e] + dflow[n + e]) - (flow[n + wi] + dflow[n + wi]));
  const float vy = 0.5f * ((flow[n + s] + dflow[n + s]) - (flow[n + no] + dflow[n + no]));
  coef[5 * n + i] = psiSmooth(ux, uy, vx, vy, eps2);
}

KERNEL void optical_flow_smoothness(__global const float* flow, __global float* coef, int width, int height,
                                    float alpha) {
  const int x = get_global_id(0), y = get_global_id(1);
  const int w = width, h = height, n = w * h;
  if (x >= w || y >= h) return;
  const int i = y * w + x;
  __global const float* psi = coef + 5 * n;
  const float we = x + 1 < w ? edgeWeight(alpha, psi[i], psi[i + 1]) : 0.0f;
  const float ww = x > 0 ? edgeWeight(alpha, psi[i - 1], psi[i]) : 0.0f;
  const float ws = y + 1 < h ? edgeWeight(alpha, psi[i], psi[i + w]) : 0.0f;
  const float wn = y > 0 ? edgeWeight(alpha, psi[i - w], psi[i]) : 0.0f;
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
  coef[i] = 1.0f / (coef[i] + sum);
  coef[n + i] = 1.0f / (coef[n + i] + sum);
}

KERNEL void optical_flow_sor(__global const float* coef, __global float* dflow, int width, int height, float omega,
                             int parity) {
  const int y = get_global_id(1);
  const int x = 2 * (int)get_global_id(0) + ((y + parity) & 1);
  const int w = width, h = height, n = w * h;
  if (x >= w || y >= h) return;
  const int i = y * w + x;
  const int e = x + 1 < w ? i + 1 : i, wi = x > 0 ? i - 1 : i;
  const int s = y + 1 < h ? i + w : i, no = y > 0 ? i - w : i;
  const float wE = coef[6 * n + i], wW = x > 0 ? coef[6 * n + i - 1] : 0.0f;
  const float wS = coef[7 * n + i], wN = y > 0 ? coef[7 * n + i - w] : 0.0f;
  const float su = wE * dflow[e] + wW * dflow[wi] + wS * dflow[s] + wN * dflow[no];
  const float sv = wE * dflow[n + e] + wW * dflow[n + wi] + wS * dflow[n + s] + wN * dflow[n + no];
  const float a12 = coef[2 * n + i];
  const float u1 = sorRelax(dflow[i], omega, coef[3 * n + i] - a12 * dflow[n + i] + su, coef[i]);
  dflow[i] = u1;
  dflow[n + i] = sorRelax(dflow[n + i], omega, coef[4 * n + i] - a12 * u1 + sv, coef[n + i]);
}

KERNEL void optical_flow_update(__global float* flow, __global const float* dflow, int width, int height) {
  const int x = get_global_id(0), y = get_global_id(1);
  if (x >= width || y >= height) return;
  const int i = y * width + x, n = width * height;
  flow[i] += dflow[i];
  flow[n + i] += dflow[n + i];
}

KERNEL void optical_flow_upsample(__global const float* coarse, __global float* fine, int wc, int hc, int wf, int hf) {
  const int x = get_global_id(0), y = get_global_id(1);
  if (x >= wf || y >= hf) return;
  const float sx = (float)wc / (float)wf, sy = (float)hc / (float)hf;
  const float gx = (float)wf / (float)wc, gy = (float)hf / (float)hc;
  const float cy = resampleCoord(y, sy, hc);
  const float cx = resampleCoord(x, sx, wc);
  const Tap t = bilinearTap(wc, hc, cx, cy);
  const int i = y * wf + x;
  fine[i] = sample(coarse, t) * gx;
  fine[wf * hf + i] = sample(coarse + wc * hc, t) * gy;
}

KERNEL void optical_flow_pack(__global const float* flow, __global float* out, int width, int height) {
  const int x = get_global_id(0), y = get_global_id(1);
  if (x >= width || y >= height) return;
  const int i = y * width + x, n = width * height;
  out[2 * i] = flow[i];
  out[2 * i + 1] = flow[n + i];
}
