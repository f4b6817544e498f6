#include "cpu/reproject.hpp"

#include <cmath>

#include "cpu/cpu_backend.hpp"

namespace strand::cpu {

void reproject(const float* disparity, int width, int height, const ReprojectParams& params, float* xyz,
               float* valid) {
  float q[16];
  for (int k = 0; k < 16; ++k) q[k] = static_cast<float>(params.q[k]);
  const float minD = params.minDisparity;
  parallelFor(height, [&](int y0, int y1) {
    for (int y = y0; y < y1; ++y) {
      const float fy = static_cast<float>(y);
      for (int x = 0; x < width; ++x) {
        const std::size_t i = static_cast<std::size_t>(y) * width + x;
        const float d = disparity[i], fx = static_cast<float>(x);
        float X = 0.0f, Y = 0.0f, Z = 0.0f;
        bool ok = std::fabs(d) <= 3.0e38f && d >= minD;
        if (ok) {
          const float hw = q[12] * fx + q[13] * fy + q[14] * d + q[15];
          ok = hw != 0.0f;
          if (ok) {
            const float iw = 1.0f / hw;
            X = (q[0] * fx + q[1] * fy + q[2] * d + q[3]) * iw;
            Y = (q[4] * fx + q[5] * fy + q[6] * d + q[7]) * iw;
            Z = (q[8] * fx + q[9] * fy + q[10] * d + q[11]) * iw;
            ok = std::fabs(X + Y + Z) <= 3.0e38f;
          }
        }
        if (!ok) X = Y = Z = 0.0f;
        xyz[3 * i] = X;
        xyz[3 * i + 1] = Y;
        xyz[3 * i + 2] = Z;
        valid[i] = ok ? 1.0f : 0.0f;
      }
    }
  });
}

}  // namespace strand::cpu
