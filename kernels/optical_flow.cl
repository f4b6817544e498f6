// Brox et al. 2004 optical flow: the passes of engine/cpu/optical_flow.cpp
// (the reference), with the same arithmetic in the same order. Twin of
// shaders/optical_flow.comp (which documents the buffer layouts);
// engine/gpu/optical_flow.cpp records the sequence.
// entries: blur_rows blur_cols downsample gradient hessian warp robust smoothness sor update upsample pack

// No fused multiply-add contraction: the cpu reference rounds every product.
#pragma OPENCL FP_CONTRACT OFF

#ifndef LOCAL_X
#define LOCAL_X 16
#endif
#ifndef LOCAL_Y
#define LOCAL_Y 16
#endif

#define KERNEL __kernel __attribute__((reqd_work_group_size(LOCAL_X, LOCAL_Y, 1)))

inline int borderIndex(int i, int n, int mirror) {
  if (mirror != 0) {
    if (i < 0) i = -i;
    if (i >= n) i = 2 * (n - 1) - i;
  }
  return clamp(i, 0, n - 1);
}

typedef struct {
  int i00, i01, i10, i11;
  float fx, fy;
} Tap;

inline Tap bilinearTap(int w, int h, float x, float y) {
  const int x0 = (int)floor(x), y0 = (int)floor(y);
  const int x1 = min(x0 + 1, w - 1), y1 = min(y0 + 1, h - 1);
  Tap t;
  t.i00 = y0 * w + x0;
  t.i01 = y0 * w + x1;
  t.i10 = y1 * w + x0;
  t.i11 = y1 * w + x1;
  t.fx = x - (float)x0;
  t.fy = y - (float)y0;
  return t;
}

inline float sample(__global const float* p, Tap t) {
  const float top = (1.0f - t.fx) * p[t.i00] + t.fx * p[t.i01];
  const float bottom = (1.0f - t.fx) * p[t.i10] + t.fx * p[t.i11];
  return (1.0f - t.fy) * top + t.fy * bottom;
}

inline float stencil5(float m2, float m1, float p1, float p2) {
  return (m2 - 8.0f * m1 + 8.0f * p1 - p2) * (1.0f / 12.0f);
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
  const float cy = clamp(((float)y + 0.5f) * sy - 0.5f, 0.0f, (float)(hs - 1));
  const float cx = clamp(((float)x + 0.5f) * sx - 0.5f, 0.0f, (float)(ws - 1));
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
  const float a = dflow[i], c = dflow[n + i];
  const float dz = iz + ix * a + iy * c;
  const float dxz = ixz + ixx * a + ixy * c;
  const float dyz = iyz + ixy * a + iyy * c;
  const float psiD = 1.0f / sqrt(dz * dz + gamma * (dxz * dxz + dyz * dyz) + eps2);
  const float g = gamma * psiD;
  coef[i] = psiD * ix * ix + g * (ixx * ixx + ixy * ixy);
  coef[n + i] = psiD * iy * iy + g * (ixy * ixy + iyy * iyy);
  coef[2 * n + i] = psiD * ix * iy + g * (ixx * ixy + ixy * iyy);
  coef[3 * n + i] = -(psiD * ix * iz + g * (ixx * ixz + ixy * iyz));
  coef[4 * n + i] = -(psiD * iy * iz + g * (ixy * ixz + iyy * iyz));

  const int ro = y * w;
  const int e = ro + borderIndex(x + 1, w, mirror), wi = ro + borderIndex(x - 1, w, mirror);
  const int s = borderIndex(y + 1, h, mirror) * w + x, no = borderIndex(y - 1, h, mirror) * w + x;
  const float ux = 0.5f * ((flow[e] + dflow[e]) - (flow[wi] + dflow[wi]));
  const float uy = 0.5f * ((flow[s] + dflow[s]) - (flow[no] + dflow[no]));
  const float vx = 0.5f * ((flow[n + e] + dflow[n + e]) - (flow[n + wi] + dflow[n + wi]));
  const float vy = 0.5f * ((flow[n + s] + dflow[n + s]) - (flow[n + no] + dflow[n + no]));
  coef[5 * n + i] = 1.0f / sqrt(ux * ux + uy * uy + vx * vx + vy * vy + eps2);
}

KERNEL void optical_flow_smoothness(__global const float* flow, __global float* coef, int width, int height,
                                    float alpha) {
  const int x = get_global_id(0), y = get_global_id(1);
  const int w = width, h = height, n = w * h;
  if (x >= w || y >= h) return;
  const int i = y * w + x;
  __global const float* psi = coef + 5 * n;
  const float we = x + 1 < w ? alpha * (0.5f * (psi[i] + psi[i + 1])) : 0.0f;
  const float ww = x > 0 ? alpha * (0.5f * (psi[i - 1] + psi[i])) : 0.0f;
  const float ws = y + 1 < h ? alpha * (0.5f * (psi[i] + psi[i + w])) : 0.0f;
  const float wn = y > 0 ? alpha * (0.5f * (psi[i - w] + psi[i])) : 0.0f;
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
  const float u1 = (1.0f - omega) * dflow[i] + omega * ((coef[3 * n + i] - a12 * dflow[n + i] + su) * coef[i]);
  dflow[i] = u1;
  dflow[n + i] = (1.0f - omega) * dflow[n + i] + omega * ((coef[4 * n + i] - a12 * u1 + sv) * coef[n + i]);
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
  const float cy = clamp(((float)y + 0.5f) * sy - 0.5f, 0.0f, (float)(hc - 1));
  const float cx = clamp(((float)x + 0.5f) * sx - 0.5f, 0.0f, (float)(wc - 1));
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
