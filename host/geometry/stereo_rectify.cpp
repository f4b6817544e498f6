#include "strand/geometry/stereo_rectify.hpp"

#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>

namespace strand::geometry {

CvCamera toCv(const Intrinsics& camera) {
  CvCamera c;
  cv::eigen2cv(camera.K, c.K);
  c.D = cv::Mat(1, 5, CV_64F);
  for (int i = 0; i < 5; ++i) c.D.at<double>(0, i) = camera.distortion[static_cast<std::size_t>(i)];
  return c;
}

void rectifyRig(StereoRig& rig, double alpha) {
  const CvCamera l = toCv(rig.left), r = toCv(rig.right);
  cv::Mat R, T, R1, R2, P1, P2, Q;
  cv::eigen2cv(rig.rightFromLeft.R, R);
  cv::eigen2cv(rig.rightFromLeft.t, T);
  cv::stereoRectify(l.K, l.D, r.K, r.D, cv::Size(rig.left.width, rig.left.height), R, T, R1, R2, P1, P2, Q,
                    cv::CALIB_ZERO_DISPARITY, alpha);
  cv::cv2eigen(R1, rig.R1);
  cv::cv2eigen(R2, rig.R2);
  cv::cv2eigen(P1, rig.P1);
  cv::cv2eigen(P2, rig.P2);
  cv::cv2eigen(Q, rig.Q);
}

}  // namespace strand::geometry
