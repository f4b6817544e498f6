#include "opencv_baseline.hpp"

#include <chrono>
#include <cmath>
#include <opencv2/imgproc.hpp>

namespace strand::bench {

namespace {
cv::Mat taps(const float* p, int n) {
  return cv::Mat(n, 1, CV_32F, const_cast<float*>(p)).clone();
}
}  // namespace

BaselineScratch prepareBaseline(const FrangiParams& params) {
  BaselineScratch s;
  s.sigmas = params.sigmas;
  for (float sigma : params.sigmas) {
    const GaussianDerivativeKernels k = makeGaussianDerivativeKernels(sigma);
    const int n = 2 * k.radius + 1;
    // sepFilter2D correlates. g0 and g2 are symmetric; g1 is odd, but Ixy
    // uses it along both axes, so the two sign flips cancel.
    s.kx.push_back(taps(k.g2(), n));  // Ixx: d2/dx2 along rows, smooth along columns
    s.ky.push_back(taps(k.g0(), n));
    s.kx.push_back(taps(k.g1(), n));  // Ixy
    s.ky.push_back(taps(k.g1(), n));
    s.kx.push_back(taps(k.g0(), n));  // Iyy
    s.ky.push_back(taps(k.g2(), n));
  }
  return s;
}

void opencvBaselineFrangi(const cv::Mat& src, const FrangiParams& params, BaselineScratch& s, cv::Mat& v,
                          double* filterMs) {
  CV_Assert(src.type() == CV_32FC1);
  v.create(src.size(), CV_32FC1);
  const float beta = params.beta, c = params.c;
  const bool bright = params.polarity == Polarity::Bright;
  double filter = 0.0;
  for (std::size_t si = 0; si < s.sigmas.size(); ++si) {
    const auto t0 = std::chrono::steady_clock::now();
    cv::sepFilter2D(src, s.ixx, CV_32F, s.kx[3 * si], s.ky[3 * si], cv::Point(-1, -1), 0.0,
                    cv::BORDER_REFLECT);
    cv::sepFilter2D(src, s.ixy, CV_32F, s.kx[3 * si + 1], s.ky[3 * si + 1], cv::Point(-1, -1), 0.0,
                    cv::BORDER_REFLECT);
    cv::sepFilter2D(src, s.iyy, CV_32F, s.kx[3 * si + 2], s.ky[3 * si + 2], cv::Point(-1, -1), 0.0,
                    cv::BORDER_REFLECT);
    filter += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();

    const float s2 = s.sigmas[si] * s.sigmas[si];
    for (int y = 0; y < src.rows; ++y) {
      const float* pxx = s.ixx.ptr<float>(y);
      const float* pxy = s.ixy.ptr<float>(y);
      const float* pyy = s.iyy.ptr<float>(y);
      float* out = v.ptr<float>(y);
      for (int x = 0; x < src.cols; ++x) {
        const float hxx = s2 * pxx[x], hxy = s2 * pxy[x], hyy = s2 * pyy[x];
        // Eigenvalues of [[hxx hxy] [hxy hyy]], ordered |l1| <= |l2|.
        const float tmp = std::sqrt((hxx - hyy) * (hxx - hyy) + 4.0f * hxy * hxy);
        const float mu1 = 0.5f * (hxx + hyy + tmp);
        const float mu2 = 0.5f * (hxx + hyy - tmp);
        const bool swap = std::fabs(mu1) < std::fabs(mu2);
        const float l1 = swap ? mu1 : mu2;
        const float l2 = swap ? mu2 : mu1;
        float value = 0.0f;
        if (bright ? l2 < 0.0f : l2 > 0.0f) {
          const float rb = l1 / l2;
          const float ss = l1 * l1 + l2 * l2;
          value = std::exp(-rb * rb / (2.0f * beta * beta)) * -std::expm1(-ss / (2.0f * c * c));
        }
        if (si == 0 || value > out[x]) out[x] = value;
      }
    }
  }
  if (filterMs) *filterMs = filter;
}

}  // namespace strand::bench
