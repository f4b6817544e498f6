#include "strand/geometry/stereo_calibration.hpp"

#include <cmath>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <opencv2/imgcodecs.hpp>

#include "strand/error.hpp"
#include "strand/geometry/camera_model.hpp"
#include "strand/io/checked_file.hpp"
#include "strand/io/library_messages.hpp"

namespace strand::geometry {
namespace {

constexpr const char* kCtx = "stereo calibration";

std::string percent(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f%%", 100 * v);
  return buf;
}

Intrinsics intrinsicsFrom(const cv::Mat& K, const cv::Mat& D, cv::Size size) {
  Intrinsics c;
  cv::cv2eigen(K, c.K);
  for (int i = 0; i < 5; ++i) c.distortion[static_cast<std::size_t>(i)] = D.at<double>(i);
  c.width = size.width;
  c.height = size.height;
  return c;
}

// One camera's intrinsics, with the conditioning check on fx, fy.
void calibrateOne(const std::vector<std::vector<cv::Point3f>>& obj,
                  const std::vector<std::vector<cv::Point2f>>& img, cv::Size size,
                  const StereoCalibrationOptions& o, const char* which, cv::Mat* K, cv::Mat* D,
                  std::array<double, 4>* stdDev) {
  std::vector<cv::Mat> rvecs, tvecs;
  cv::Mat stdIntr, stdExtr, perView;
  *D = cv::Mat::zeros(1, 5, CV_64F);
  try {
    cv::calibrateCamera(obj, img, size, *K, *D, rvecs, tvecs, stdIntr, stdExtr, perView, o.flags);
  } catch (const cv::Exception& e) {
    throw Error(ErrorCode::InvalidArgument, kCtx,
                std::string(which) + " camera: calibration failed: " + e.err);
  }
  const double fx = K->at<double>(0, 0), fy = K->at<double>(1, 1);
  const double sfx = stdIntr.at<double>(0), sfy = stdIntr.at<double>(1);
  require(cv::checkRange(*K) && cv::checkRange(*D) && fx > 0 && fy > 0, ErrorCode::InvalidArgument, kCtx,
          std::string(which) + " camera: singular calibration (non-finite or non-positive focal length)");
  const double rel = std::max(sfx / fx, sfy / fy);
  require(std::isfinite(rel) && rel <= o.maxFocalUncertainty, ErrorCode::InvalidArgument, kCtx,
          std::string(which) + " camera: ill-conditioned calibration: focal length uncertain by " +
              percent(rel) + " (limit " + percent(o.maxFocalUncertainty) +
              "); add views with the pattern tilted in different directions");
  for (int i = 0; i < 4; ++i) (*stdDev)[static_cast<std::size_t>(i)] = stdIntr.at<double>(i);
  D->convertTo(*D, CV_64F);
  *D = D->reshape(1, 1).colRange(0, 5).clone();
}

}  // namespace

StereoCalibrationResult calibrateStereo(const std::vector<cv::Mat>& left, const std::vector<cv::Mat>& right,
                                        const std::vector<std::string>& leftNames,
                                        const std::vector<std::string>& rightNames,
                                        const PatternSpec& pattern, const StereoCalibrationOptions& o) {
  validatePattern(pattern);
  require(left.size() == right.size() && leftNames.size() == left.size() && rightNames.size() == right.size(),
          ErrorCode::InvalidArgument, kCtx,
          "left and right lists differ in length (" + std::to_string(left.size()) + " vs " +
              std::to_string(right.size()) + ")");
  require(o.minViews >= 2, ErrorCode::InvalidArgument, kCtx, "minViews must be >= 2");
  require(!(o.flags & (cv::CALIB_RATIONAL_MODEL | cv::CALIB_THIN_PRISM_MODEL | cv::CALIB_TILTED_MODEL)),
          ErrorCode::InvalidArgument, kCtx,
          "only the 5-coefficient distortion model (k1, k2, p1, p2, k3) is supported");
  require(o.maxViewError >= 0 && o.maxFocalUncertainty > 0, ErrorCode::InvalidArgument, kCtx,
          "maxViewError must be >= 0 and maxFocalUncertainty > 0");
  StereoCalibrationResult res;
  cv::Size size;
  std::vector<std::vector<cv::Point2f>> imgL, imgR;
  std::vector<std::size_t> usedIndex;
  for (std::size_t i = 0; i < left.size(); ++i) {
    StereoViewReport v;
    v.left = leftNames[i];
    v.right = rightNames[i];
    if (left[i].empty() || right[i].empty()) {
      v.reason = std::string(left[i].empty() ? "left" : "right") + ": cannot read image";
    } else if (left[i].size() != right[i].size()) {
      v.reason = "left and right images differ in size";
    } else if (!size.empty() && left[i].size() != size) {
      v.reason = "image size " + std::to_string(left[i].cols) + "x" + std::to_string(left[i].rows) +
                 " differs from the first pair's " + std::to_string(size.width) + "x" +
                 std::to_string(size.height);
    } else {
      std::vector<Eigen::Vector2d> pl, pr;
      std::string why;
      if (!detectPattern(left[i], pattern, &pl, &why)) {
        v.reason = "left: " + why;
      } else if (!detectPattern(right[i], pattern, &pr, &why)) {
        v.reason = "right: " + why;
      } else {
        if (size.empty()) size = left[i].size();
        std::vector<cv::Point2f> cl, cr;
        for (const auto& p : pl) cl.emplace_back(float(p.x()), float(p.y()));
        for (const auto& p : pr) cr.emplace_back(float(p.x()), float(p.y()));
        imgL.push_back(std::move(cl));
        imgR.push_back(std::move(cr));
        usedIndex.push_back(i);
        v.used = true;
      }
    }
    res.views.push_back(std::move(v));
  }
  auto rejectedList = [&] {
    std::string s;
    for (const auto& v : res.views)
      if (!v.used) s += "; " + v.left + " + " + v.right + ": " + v.reason;
    return s;
  };
  const std::vector<cv::Point3f> obj1 = patternPointsCv(pattern);
  cv::Mat K1, D1, K2, D2, R, T, E, F, perView;
  for (int pass = 0; pass < 2; ++pass) {
    require(static_cast<int>(usedIndex.size()) >= o.minViews, ErrorCode::InvalidArgument, kCtx,
            "too few pattern detections: " + std::to_string(usedIndex.size()) + " usable pairs of " +
                std::to_string(left.size()) + " (need " + std::to_string(o.minViews) + ")" + rejectedList());
    const std::vector<std::vector<cv::Point3f>> obj(usedIndex.size(), obj1);
    calibrateOne(obj, imgL, size, o, "left", &K1, &D1, &res.stdLeft);
    calibrateOne(obj, imgR, size, o, "right", &K2, &D2, &res.stdRight);
    try {
      res.rms = cv::stereoCalibrate(
          obj, imgL, imgR, K1, D1, K2, D2, size, R, T, E, F, perView, cv::CALIB_USE_INTRINSIC_GUESS | o.flags,
          cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 100, 1e-10));
    } catch (const cv::Exception& e) {
      throw Error(ErrorCode::InvalidArgument, kCtx, std::string("stereo calibration failed: ") + e.err);
    }
    require(std::isfinite(res.rms) && cv::checkRange(R) && cv::checkRange(T) && cv::norm(T) > 0,
            ErrorCode::InvalidArgument, kCtx,
            "singular stereo calibration (non-finite result or zero baseline)");
    for (std::size_t k = 0; k < usedIndex.size(); ++k) {
      res.views[usedIndex[k]].rmsLeft = perView.at<double>(static_cast<int>(k), 0);
      res.views[usedIndex[k]].rmsRight = perView.at<double>(static_cast<int>(k), 1);
    }
    if (pass == 1 || o.maxViewError <= 0) break;
    // Drop the pairs over the limit and calibrate again without them.
    std::vector<std::size_t> keep;
    std::vector<std::vector<cv::Point2f>> kl, kr;
    for (std::size_t k = 0; k < usedIndex.size(); ++k) {
      StereoViewReport& v = res.views[usedIndex[k]];
      const double worst = std::max(v.rmsLeft, v.rmsRight);
      if (worst > o.maxViewError) {
        v.used = false;
        char buf[96];
        std::snprintf(buf, sizeof buf, "reprojection error %.3f px over the limit %.3f px", worst,
                      o.maxViewError);
        v.reason = buf;
      } else {
        keep.push_back(usedIndex[k]);
        kl.push_back(imgL[k]);
        kr.push_back(imgR[k]);
      }
    }
    if (keep.size() == usedIndex.size()) break;
    usedIndex = std::move(keep);
    imgL = std::move(kl);
    imgR = std::move(kr);
  }
  res.usedViews = static_cast<int>(usedIndex.size());
  cv::Mat R1, R2, P1, P2, Q;
  cv::stereoRectify(K1, D1, K2, D2, size, R, T, R1, R2, P1, P2, Q, cv::CALIB_ZERO_DISPARITY, o.rectifyAlpha);
  StereoRig& rig = res.rig;
  rig.left = intrinsicsFrom(K1, D1, size);
  rig.right = intrinsicsFrom(K2, D2, size);
  cv::cv2eigen(R, rig.rightFromLeft.R);
  cv::Mat Td;
  T.convertTo(Td, CV_64F);
  rig.rightFromLeft.t = Eigen::Vector3d(Td.at<double>(0), Td.at<double>(1), Td.at<double>(2));
  cv::cv2eigen(E, rig.E);
  cv::cv2eigen(F, rig.F);
  cv::cv2eigen(R1, rig.R1);
  cv::cv2eigen(R2, rig.R2);
  cv::cv2eigen(P1, rig.P1);
  cv::cv2eigen(P2, rig.P2);
  cv::cv2eigen(Q, rig.Q);
  validateRig(rig);
  return res;
}

StereoCalibrationResult calibrateStereoFiles(const std::vector<std::string>& leftPaths,
                                             const std::vector<std::string>& rightPaths,
                                             const PatternSpec& pattern,
                                             const StereoCalibrationOptions& options) {
  require(leftPaths.size() == rightPaths.size(), ErrorCode::InvalidArgument, kCtx,
          std::to_string(leftPaths.size()) + " left images but " + std::to_string(rightPaths.size()) +
              " right images");
  std::vector<cv::Mat> l, r;
  auto load = [](const std::string& p) {
    io::checkImageFile(p);  // regular, complete, within the pixel cap
    try {
      return io::decodeImageFile(p, cv::IMREAD_GRAYSCALE);
    } catch (const Error&) {
      return cv::Mat();  // the view is skipped with "cannot read image"
    }
  };
  for (std::size_t i = 0; i < leftPaths.size(); ++i) {
    l.push_back(load(leftPaths[i]));
    r.push_back(load(rightPaths[i]));
  }
  return calibrateStereo(l, r, leftPaths, rightPaths, pattern, options);
}

}  // namespace strand::geometry
