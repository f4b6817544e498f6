#include "strand/eval/synthetic_thread.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <string>

#include "strand/error.hpp"
#include "strand/eval/scene_options.hpp"
#include "strand/eval/synthetic_target.hpp"
#include "strand/geometry/camera_model.hpp"
#include "strand/geometry/stereo_rectify.hpp"

namespace strand::eval {
namespace {

// The tissue texture covers this part of the plane z = kTissueDepthMm.
constexpr double kTexelMm = 0.5, kTextureX0 = -220.0, kTextureY0 = -200.0;
constexpr int kTextureCols = 900, kTextureRows = 800;

// Unit-variance smooth noise with a correlation length of sigmaMm.
cv::Mat smoothNoise(cv::RNG& rng, double sigmaMm) {
  cv::Mat n(kTextureRows, kTextureCols, CV_32F);
  rng.fill(n, cv::RNG::NORMAL, 0.0, 1.0);
  const double s = sigmaMm / kTexelMm;
  cv::GaussianBlur(n, n, cv::Size(0, 0), s, s, cv::BORDER_REFLECT);
  cv::Scalar mean, stddev;
  cv::meanStdDev(n, mean, stddev);
  return (n - mean[0]) / std::max(stddev[0], 1e-12);
}

// Tissue-like reflectance: smooth blotches at three scales, 90..230.
cv::Mat tissueTexture(std::uint32_t seed) {
  cv::RNG rng(0x7157u ^ (static_cast<std::uint64_t>(seed) * 2654435761u));
  cv::Mat t =
      160.0 + 28.0 * smoothNoise(rng, 12.0) + 14.0 * smoothNoise(rng, 3.0) + 6.0 * smoothNoise(rng, 1.0);
  cv::Mat clamped;
  cv::min(cv::max(t, 90.0), 230.0, clamped);
  return clamped;
}

// The tissue plane as the view sees it: each pixel's ray meets the plane.
cv::Mat tissueView(const cv::Mat& texture, const geometry::View& view, int width, int height) {
  cv::Mat mapX(height, width, CV_32F), mapY(height, width, CV_32F);
  const Eigen::Vector3d c = geometry::viewCentre(view);
  for (int v = 0; v < height; ++v) {
    for (int u = 0; u < width; ++u) {
      const Eigen::Vector3d ray = geometry::pixelRay(view, Eigen::Vector2d(u, v));
      const double lambda = (kTissueDepthMm - c.z()) / ray.z();
      const Eigen::Vector3d x = c + lambda * ray;
      mapX.at<float>(v, u) = static_cast<float>((x.x() - kTextureX0) / kTexelMm);
      mapY.at<float>(v, u) = static_cast<float>((x.y() - kTextureY0) / kTexelMm);
    }
  }
  cv::Mat out;
  cv::remap(texture, out, mapX, mapY, cv::INTER_LINEAR, cv::BORDER_REFLECT);
  return out;
}

// Adds the thread's coverage of each pixel (max over its segments): a
// tube of radius r px at distance d covers about clamp(r + 1/2 - d) of a
// pixel, at most 2r where it is thinner than a pixel.
void drawThread(cv::Mat& coverage, const geometry::View& view, const tracking::ThreadCurve& curve,
                double diameterMm) {
  const double f = view.camera.K(0, 0);
  // About 0.2 px between samples at the nearest depth we draw.
  const double step = std::clamp(0.2 * 150.0 / f, 0.01, 0.5);
  const int count = std::max(2, static_cast<int>(std::ceil(2.0 * curve.length() / step)));
  std::vector<Eigen::Vector2d> px;
  std::vector<double> radius;
  px.reserve(static_cast<std::size_t>(count));
  radius.reserve(static_cast<std::size_t>(count));
  for (int i = 0; i < count; ++i) {
    const Eigen::Vector3d x = curve.point(static_cast<double>(i) / (count - 1));
    Eigen::Vector2d uv;
    if (!geometry::tryProjectPixel(view, x, &uv)) continue;
    px.push_back(uv);
    radius.push_back(f * 0.5 * diameterMm / geometry::depthInView(view, x));
  }
  if (px.size() < 2) return;
  // The thread is cut flat at its ends (as a suture is cut, or where it
  // enters the tissue): the segments near an end cover nothing beyond the
  // line across it there, so the thread in the pictures is as long as the
  // truth's curve (round caps would add a radius at each end).
  std::vector<double> arc(px.size(), 0.0);
  for (std::size_t i = 1; i < px.size(); ++i) arc[i] = arc[i - 1] + (px[i] - px[i - 1]).norm();
  const Eigen::Vector2d startOut = (px.front() - px[std::min<std::size_t>(px.size() - 1, 4)]).normalized();
  const Eigen::Vector2d endOut =
      (px.back() - px[px.size() - 1 - std::min<std::size_t>(px.size() - 1, 4)]).normalized();
  for (std::size_t i = 1; i < px.size(); ++i) {
    const Eigen::Vector2d a = px[i - 1], d = px[i] - px[i - 1];
    const double nearEnd = std::max(radius[i - 1], radius[i]) + 2.0;
    const bool cutStart = arc[i] < nearEnd, cutEnd = arc.back() - arc[i - 1] < nearEnd;
    const double r0 = radius[i - 1], r1 = radius[i], reach = std::max(r0, r1) + 1.0;
    const int x0 = std::max(0, static_cast<int>(std::floor(std::min(a.x(), px[i].x()) - reach)));
    const int x1 =
        std::min(coverage.cols - 1, static_cast<int>(std::ceil(std::max(a.x(), px[i].x()) + reach)));
    const int y0 = std::max(0, static_cast<int>(std::floor(std::min(a.y(), px[i].y()) - reach)));
    const int y1 =
        std::min(coverage.rows - 1, static_cast<int>(std::ceil(std::max(a.y(), px[i].y()) + reach)));
    const double dd = d.squaredNorm();
    for (int y = y0; y <= y1; ++y) {
      float* row = coverage.ptr<float>(y);
      for (int x = x0; x <= x1; ++x) {
        const Eigen::Vector2d q(x, y);
        const double t = dd > 0 ? std::clamp((q - a).dot(d) / dd, 0.0, 1.0) : 0.0;
        const double dist = (q - (a + t * d)).norm();
        const double r = r0 + t * (r1 - r0);
        double cov = std::clamp(r + 0.5 - dist, 0.0, std::min(1.0, 2.0 * r));
        if (cutStart) cov *= std::clamp(0.5 - (q - px.front()).dot(startOut), 0.0, 1.0);
        if (cutEnd) cov *= std::clamp(0.5 - (q - px.back()).dot(endOut), 0.0, 1.0);
        row[x] = std::max(row[x], static_cast<float>(cov));
      }
    }
  }
}

double rounded(double v) {
  return std::round(v * 1e6) / 1e6;
}

io::Json pointList(const Eigen::Matrix3Xd& p) {
  io::Json list = io::Json::array();
  for (Eigen::Index i = 0; i < p.cols(); ++i)
    list.push_back({rounded(p(0, i)), rounded(p(1, i)), rounded(p(2, i))});
  return list;
}

bool isStatic(ThreadCase c) {
  return c == ThreadCase::Pattern || c == ThreadCase::PatternPlus15X || c == ThreadCase::PatternMinus15X ||
         c == ThreadCase::PatternPlus15Y || c == ThreadCase::PatternMinus15Y;
}

}  // namespace

void ThreadSceneOptions::validate() const {
  const std::string what = "thread scene";
  // The scene fills about 0.6 of the width vertically; far taller views reach
  // where the lens model folds over.
  requireSceneSize(width, height, 16, 8192);
  requireSceneFps(fps);
  require(std::isfinite(diameterMm) && diameterMm > 0 && diameterMm <= 10, ErrorCode::InvalidArgument,
          "--diameter", "must be in (0, 10] mm");
  require(std::isfinite(blurSigmaPx) && blurSigmaPx >= 0 && blurSigmaPx <= 20, ErrorCode::InvalidArgument,
          "--blur", "must be in [0, 20] px");
  require(std::isfinite(noiseSigma) && noiseSigma >= 0 && noiseSigma <= 100, ErrorCode::InvalidArgument,
          "--noise", "must be in [0, 100] grey levels");
  require(std::isfinite(threadGrey) && threadGrey >= 0 && threadGrey <= 255, ErrorCode::InvalidArgument, what,
          "thread grey level must be 0..255");
}

geometry::StereoRig makeThreadRig(int width, int height) {
  require(width >= 16 && height >= 16, ErrorCode::InvalidArgument, "thread rig", "image size too small");
  geometry::StereoRig rig;
  const double f = 1.35 * width;
  for (geometry::Intrinsics* cam : {&rig.left, &rig.right}) {
    const double scale = cam == &rig.left ? 1.0 : 1.01;  // two real cameras never quite agree
    cam->K << f * scale, 0, 0.5 * (width - 1) + (scale - 1) * width, 0, f * scale, 0.5 * (height - 1), 0, 0,
        1;
    cam->distortion = {-0.04, 0.01, 0, 0, 0};
    cam->width = width;
    cam->height = height;
  }
  // The right camera kRigBaselineMm to the right, turned towards the scene centre.
  rig.rightFromLeft = lookAt(Eigen::Vector3d(kRigBaselineMm, 0, 0), kSceneCentre, Eigen::Vector3d::UnitY());
  geometry::updateEpipolar(rig);
  geometry::rectifyRig(rig);
  return rig;
}

ThreadScene::ThreadScene(ThreadCase c, ThreadSceneOptions options)
    : case_(c), options_(options), static_(isStatic(c)) {
  options_.validate();
  rig_ = makeThreadRig(options_.width, options_.height);
  const cv::Mat texture = tissueTexture(options_.seed);
  tissue_[0] = tissueView(texture, geometry::leftView(rig_), options_.width, options_.height);
  tissue_[1] = tissueView(texture, geometry::rightView(rig_), options_.width, options_.height);
  if (static_) staticThreads_ = threadCaseShapes(case_, 0.0);
}

std::vector<tracking::ThreadCurve> ThreadScene::threads(int frame) const {
  require(frame >= 0, ErrorCode::InvalidArgument, "thread scene", "frame index must be non-negative");
  return static_ ? staticThreads_ : threadCaseShapes(case_, timeOf(frame));
}

cv::Mat ThreadScene::renderView(int frame, int view,
                                const std::vector<tracking::ThreadCurve>& threads) const {
  const geometry::View v = view == 0 ? geometry::leftView(rig_) : geometry::rightView(rig_);
  cv::Mat coverage = cv::Mat::zeros(options_.height, options_.width, CV_32F);
  for (const tracking::ThreadCurve& t : threads) drawThread(coverage, v, t, options_.diameterMm);
  cv::Mat image = tissue_[view].mul(1.0 - coverage) + options_.threadGrey * coverage;
  if (options_.blurSigmaPx > 0)
    cv::GaussianBlur(image, image, cv::Size(0, 0), options_.blurSigmaPx, options_.blurSigmaPx,
                     cv::BORDER_REFLECT);
  if (options_.noiseSigma > 0) {
    cv::RNG rng(static_cast<std::uint64_t>(options_.seed) * 1000003u +
                static_cast<std::uint64_t>(frame) * 2u + static_cast<std::uint64_t>(view));
    cv::Mat noise(image.size(), CV_32F);
    rng.fill(noise, cv::RNG::NORMAL, 0.0, options_.noiseSigma);
    image += noise;
  }
  cv::Mat out;
  image.convertTo(out, CV_8U);  // rounds and saturates
  return out;
}

StereoPicture ThreadScene::render(int frame) const {
  return render(frame, threads(frame));
}

StereoPicture ThreadScene::render(int frame, const std::vector<tracking::ThreadCurve>& threads) const {
  return {renderView(frame, 0, threads), renderView(frame, 1, threads)};
}

io::Json ThreadScene::truth(int frame) const {
  return truth(frame, threads(frame));
}

io::Json ThreadScene::truth(int frame, const std::vector<tracking::ThreadCurve>& threads) const {
  io::Json j;
  j["frame"] = frame;
  j["time_s"] = rounded(timeOf(frame));
  j["case"] = toString(case_);
  io::Json list = io::Json::array();
  for (const tracking::ThreadCurve& t : threads) {
    io::Json thread;
    thread["length_mm"] = rounded(t.length());
    thread["diameter_mm"] = options_.diameterMm;
    thread["points_mm"] = pointList(t.pointsEvery(1.0));
    thread["control_points_mm"] = pointList(t.controlPoints());
    const Eigen::VectorXd k = t.knots();
    io::Json knots = io::Json::array();
    for (Eigen::Index i = 0; i < k.size(); ++i) knots.push_back(k(i));
    thread["knots"] = std::move(knots);
    list.push_back(std::move(thread));
  }
  j["threads"] = std::move(list);
  return j;
}

}  // namespace strand::eval
