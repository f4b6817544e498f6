#include "strand/io/overlay.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "strand/error.hpp"
#include "strand/io/image_io.hpp"

namespace strand::io {

cv::Mat greyPicture(const Image& grey) {
  require(grey.channels() == 1, ErrorCode::InvalidImage, "greyPicture", "expected 1 channel");
  cv::Mat m(grey.height(), grey.width(), CV_8UC1);
  for (int y = 0; y < grey.height(); ++y)
    for (int x = 0; x < grey.width(); ++x)
      m.at<std::uint8_t>(y, x) =
          static_cast<std::uint8_t>(std::lround(255.0f * std::clamp(grey.at(x, y), 0.0f, 1.0f)));
  cv::Mat bgr;
  cv::cvtColor(m, bgr, cv::COLOR_GRAY2BGR);
  return bgr;
}

cv::Mat ridgeOverlay(const Image& grey, const Image& direction) {
  require(grey.width() == direction.width() && grey.height() == direction.height(), ErrorCode::InvalidImage,
          "ridgeOverlay", "the frame and the direction field differ in size");
  const cv::Mat frame = greyPicture(grey);
  const cv::Mat colour = directionPicture(direction);
  cv::Mat out(frame.size(), CV_8UC3);
  for (int y = 0; y < out.rows; ++y) {
    for (int x = 0; x < out.cols; ++x) {
      const cv::Vec3b f = frame.at<cv::Vec3b>(y, x), c = colour.at<cv::Vec3b>(y, x);
      // directionPicture's brightness (HSV value) a is the scaled magnitude,
      // so c is the full-brightness hue times a: (1 - a) f + a (c / a).
      const float a = static_cast<float>(std::max({c[0], c[1], c[2]})) / 255.0f;
      cv::Vec3b& o = out.at<cv::Vec3b>(y, x);
      for (int k = 0; k < 3; ++k) o[k] = cv::saturate_cast<std::uint8_t>((1 - a) * f[k] + c[k]);
    }
  }
  return out;
}

}  // namespace strand::io
