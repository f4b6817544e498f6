#include "strand/geometry/mirror_side.hpp"

#include <cmath>
#include <limits>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <string>

#include "strand/error.hpp"
#include "strand/geometry/stereo_rectify.hpp"

namespace strand::geometry {

double patternDistance(const Intrinsics& camera, const PatternSpec& pattern,
                       const std::vector<Eigen::Vector2d>& pixels) {
  std::vector<cv::Point3d> obj;
  for (const Eigen::Vector3d& p : patternPoints(pattern)) obj.emplace_back(p.x(), p.y(), p.z());
  require(pixels.size() == obj.size(), ErrorCode::InvalidArgument, "pattern distance",
          std::to_string(pixels.size()) + " points for a " + std::to_string(pattern.grid.width) + "x" +
              std::to_string(pattern.grid.height) + " grid");
  cv::Point3d centre(0, 0, 0);
  for (const auto& p : obj) centre += p / static_cast<double>(obj.size());
  const CvCamera cam = toCv(camera);
  double bestError = std::numeric_limits<double>::infinity(), distance = 0;
  for (const auto& perm : gridSymmetries(pattern.grid)) {
    std::vector<cv::Point2d> img;
    for (std::size_t i = 0; i < obj.size(); ++i) {
      const Eigen::Vector2d& p = pixels[static_cast<std::size_t>(perm[i])];
      img.emplace_back(p.x(), p.y());
    }
    std::vector<cv::Mat> rvecs, tvecs;
    cv::Mat errors;
    try {
      cv::solvePnPGeneric(obj, img, cam.K, cam.D, rvecs, tvecs, false, cv::SOLVEPNP_IPPE, cv::noArray(),
                          cv::noArray(), errors);
    } catch (const cv::Exception&) {
      continue;  // this labelling has no pose; another may
    }
    for (std::size_t k = 0; k < rvecs.size(); ++k) {
      const double e = errors.at<double>(static_cast<int>(k));
      if (!(e < bestError)) continue;
      cv::Mat R;
      cv::Rodrigues(rvecs[k], R);
      cv::Mat c = R * cv::Mat(centre) + tvecs[k];
      if (c.at<double>(2) <= 0) continue;  // behind the camera
      bestError = e;
      distance = cv::norm(c);
    }
  }
  require(distance > 0, ErrorCode::InvalidArgument, "pattern distance",
          "no pose of the pattern fits the detected points");
  return distance;
}

MirrorSideCheck checkMirrorSide(const Intrinsics& camera, const PatternSpec& pattern,
                                const std::vector<Eigen::Vector2d>& direct,
                                const std::vector<Eigen::Vector2d>& mirrored, double margin) {
  MirrorSideCheck c;
  c.directDistance = patternDistance(camera, pattern, direct);
  c.mirrorDistance = patternDistance(camera, pattern, mirrored);
  c.swapped = c.directDistance > c.mirrorDistance * (1 + margin);
  return c;
}

}  // namespace strand::geometry
