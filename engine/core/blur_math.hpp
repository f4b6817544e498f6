// Per-pixel steps of the two directional-blur modes, shared by the cpu
// backend; shaders/directional_blur_math.glsl (used by both GPU programs)
// follows the same order of operations.
#pragma once

#include <cmath>

namespace strand {

// Algorithm 1, one neighbour: add it when it agrees with the running sum,
// subtract it otherwise.
inline void signAccumulate(float& vx, float& vy, float nx, float ny, float g) {
  const float d = vx * nx + vy * ny;
  const float sg = d > 0.0f ? g : -g;  // branch-free, so loops over pixels vectorise
  vx += sg * nx;
  vy += sg * ny;
}

// Double-angle form of a vector (x, y) = m (cos p, sin p), weighted by its
// magnitude: m (cos 2p, sin 2p) = ((x^2 - y^2) / m, 2xy / m).
inline void tensorAccumulate(float& zx, float& zy, float x, float y, float g) {
  const float m2 = x * x + y * y;
  if (m2 > 0.0f) {
    const float inv = 1.0f / std::sqrt(m2);
    zx += g * (x * x - y * y) * inv;
    zy += g * (2.0f * x * y) * inv;
  }
}

// Back from the double angle: |z| along arg(z)/2, with x >= 0.
inline void tensorResolve(float zx, float zy, float& ox, float& oy) {
  const float m = std::sqrt(zx * zx + zy * zy);
  if (m <= 0.0f) {
    ox = 0.0f;
    oy = 0.0f;
    return;
  }
  const float c2 = zx / m;
  const float cx = std::sqrt(std::fmax(0.0f, 0.5f * (1.0f + c2)));
  const float sy = std::sqrt(std::fmax(0.0f, 0.5f * (1.0f - c2)));
  ox = m * cx;
  oy = m * (zy < 0.0f ? -sy : sy);
}

}  // namespace strand
