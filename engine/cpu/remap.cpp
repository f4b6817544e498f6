#include "cpu/remap.hpp"

#include <algorithm>
#include <cmath>

#include "cpu/cpu_backend.hpp"

namespace strand::cpu {

void remap(const RemapImages& im, const RemapParams& params) {
  const int ch = params.channels;
  const bool replicate = params.border == RemapBorder::Replicate;
  const float bv = params.borderValue;
  parallelFor(im.height, [&](int y0, int y1) {
    for (int y = y0; y < y1; ++y) {
      for (int x = 0; x < im.width; ++x) {
        const std::size_t i = static_cast<std::size_t>(y) * im.width + x;
        float* out = im.dst + i * ch;
        float sx = im.mapX[i * im.mapStride], sy = im.mapY[i * im.mapStride];
        if (!(std::fabs(sx) <= 3.0e38f) || !(std::fabs(sy) <= 3.0e38f)) {  // NaN or inf
          for (int c = 0; c < ch; ++c) out[c] = bv;
          continue;
        }
        // Beyond one pixel outside, every tap is outside: clamping there
        // changes nothing and keeps the integer conversion in range.
        sx = std::clamp(sx, -2.0f, static_cast<float>(im.srcWidth) + 1.0f);
        sy = std::clamp(sy, -2.0f, static_cast<float>(im.srcHeight) + 1.0f);
        const float fx0 = std::floor(sx), fy0 = std::floor(sy);
        const float ax = sx - fx0, ay = sy - fy0;
        const int xa = static_cast<int>(fx0), ya = static_cast<int>(fy0);
        if (xa >= 0 && ya >= 0 && xa + 1 < im.srcWidth && ya + 1 < im.srcHeight) {
          // All four taps inside (the common case): no border rule.
          const float* s0 = im.src + (static_cast<std::size_t>(ya) * im.srcWidth + xa) * ch;
          const float* s1 = s0 + static_cast<std::size_t>(im.srcWidth) * ch;
          for (int c = 0; c < ch; ++c) {
            const float top = (1.0f - ax) * s0[c] + ax * s0[ch + c];
            const float bottom = (1.0f - ax) * s1[c] + ax * s1[ch + c];
            out[c] = (1.0f - ay) * top + ay * bottom;
          }
          continue;
        }
        const int xs[2] = {xa, xa + 1}, ys[2] = {ya, ya + 1};
        float tap[2][2][4];
        for (int r = 0; r < 2; ++r) {
          for (int k = 0; k < 2; ++k) {
            int tx = xs[k], ty = ys[r];
            const bool inside = tx >= 0 && tx < im.srcWidth && ty >= 0 && ty < im.srcHeight;
            if (!inside && !replicate) {
              for (int c = 0; c < ch; ++c) tap[r][k][c] = bv;
              continue;
            }
            tx = std::clamp(tx, 0, im.srcWidth - 1);
            ty = std::clamp(ty, 0, im.srcHeight - 1);
            const float* s = im.src + (static_cast<std::size_t>(ty) * im.srcWidth + tx) * ch;
            for (int c = 0; c < ch; ++c) tap[r][k][c] = s[c];
          }
        }
        for (int c = 0; c < ch; ++c) {
          const float top = (1.0f - ax) * tap[0][0][c] + ax * tap[0][1][c];
          const float bottom = (1.0f - ax) * tap[1][0][c] + ax * tap[1][1][c];
          out[c] = (1.0f - ay) * top + ay * bottom;
        }
      }
    }
  });
}

}  // namespace strand::cpu
