#include "strand/motion/motion_overlay.hpp"

#include <opencv2/imgproc.hpp>
#include <vector>

#include "strand/error.hpp"
#include "strand/io/overlay.hpp"

namespace strand::motion {
namespace {

// Pictures are drawn with 4 bits of sub-pixel precision, so the axis and tip
// land where regionAxis put them, not on the nearest pixel.
constexpr int kShift = 4;
cv::Point fixedPoint(const Eigen::Vector2d& p) {
  return {cvRound(p.x() * (1 << kShift)), cvRound(p.y() * (1 << kShift))};
}

const cv::Scalar kOutline(0, 220, 0), kAxis(0, 220, 255), kTip(40, 40, 255);

}  // namespace

cv::Mat motionOverlay(const Image& grey, const LabelMask& mask, const RegionAxis& axis) {
  require(grey.width() == mask.width() && grey.height() == mask.height(), ErrorCode::InvalidImage,
          "motionOverlay", "the frame and the mask differ in size");
  cv::Mat out = io::greyPicture(grey);
  if (mask.count() == 0) return out;
  cv::Mat m(mask.height(), mask.width(), CV_8UC1);
  for (int y = 0; y < mask.height(); ++y)
    for (int x = 0; x < mask.width(); ++x) m.at<std::uint8_t>(y, x) = mask.at(x, y) ? 255 : 0;
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(m, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
  cv::drawContours(out, contours, -1, kOutline, 1, cv::LINE_8);
  if (axis.status == AxisStatus::Ok || axis.status == AxisStatus::NoTip) {
    // From as far behind the centroid as the tip is ahead of it, to the tip;
    // +-2 major standard deviations without a tip.
    const double reach = axis.valid() ? (axis.tip - axis.centroid).norm() : 2 * axis.majorStd;
    const Eigen::Vector2d from = axis.centroid - reach * axis.direction;
    const Eigen::Vector2d to =
        axis.valid() ? axis.tip : Eigen::Vector2d(axis.centroid + reach * axis.direction);
    cv::line(out, fixedPoint(from), fixedPoint(to), kAxis, 1, cv::LINE_AA, kShift);
  }
  if (axis.valid()) cv::circle(out, fixedPoint(axis.tip), 3 << kShift, kTip, 1, cv::LINE_AA, kShift);
  return out;
}

}  // namespace strand::motion
