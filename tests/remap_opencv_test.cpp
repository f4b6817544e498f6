// The remap stage against cv::remap (INTER_LINEAR), and the rectification
// maps against the camera model they come from.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "remap_fixtures.hpp"
#include "strand/geometry/camera_model.hpp"
#include "strand/remap.hpp"
#include "support/test_support.hpp"

using namespace strand;
using namespace strand::test;

namespace {

cv::Mat toMat(const Image& img) {
  cv::Mat m(img.height(), img.width(), CV_32FC(img.channels()));
  std::memcpy(m.data, img.data(), img.bytes());
  return m;
}

Image cvRemap(const Image& src, const Image& map, RemapBorder border, float value) {
  cv::Mat out;
  cv::remap(toMat(src), out, toMat(map), cv::noArray(), cv::INTER_LINEAR,
            border == RemapBorder::Constant ? cv::BORDER_CONSTANT : cv::BORDER_REPLICATE,
            cv::Scalar::all(value));
  Image r(src.width(), src.height(), src.channels());
  std::memcpy(r.data(), out.data, r.bytes());
  return r;
}

Image runRemap(Backend& backend, const Image& src, const Image& map, const RemapParams& p) {
  return runStage(backend, makeRemapStage(p), {{"image", src}, {"map", map}}, {"remapped"}).at("remapped");
}

}  // namespace

TEST(RemapOpenCV, MatchesCvRemapEverywhereOnItsCoordinateGrid) {
  // cv::remap rounds float maps to 1/32 pixel; on that grid it and strand
  // compute the same bilinear sum, borders included.
  const Image map = quantized(leavingMap());
  for (BackendKind kind : availableBackends()) {
    std::string why;
    auto backend = makeBackend(kind, &why);
    ASSERT_TRUE(backend) << why;
    float worst = 0;
    for (RemapBorder border : {RemapBorder::Constant, RemapBorder::Replicate}) {
      for (int ch : {1, 3}) {
        RemapParams p;
        p.border = border;
        p.borderValue = 0.3f;
        p.channels = ch;
        const Image src = remapTestImage(ch, 0.1, 9);
        const float d = maxAbsDiff(runRemap(*backend, src, map, p), cvRemap(src, map, border, 0.3f));
        EXPECT_LE(d, 2e-6f) << toString(kind) << " border " << static_cast<int>(border) << " ch " << ch;
        worst = std::max(worst, d);
      }
    }
    std::printf("[ info ] %s vs cv::remap on the 1/32 grid, borders included: %.2e\n", toString(kind), worst);
  }
}

TEST(RemapOpenCV, RectificationMatchesCvRemapAwayFromBorders) {
  // With arbitrary maps cv::remap's coordinates are off by up to 1/64 pixel
  // per axis, so the two differ by at most (Gx + Gy) / 64, G the largest
  // step between neighbouring pixels.
  const geometry::StereoRig rig = smallRectifiedRig();
  const geometry::RectificationMaps maps = geometry::rectificationMaps(rig);
  const Image src = remapTestImage(1);
  float gx = 0, gy = 0;
  for (int y = 0; y + 1 < kRemapH; ++y) {
    for (int x = 0; x + 1 < kRemapW; ++x) {
      gx = std::max(gx, std::fabs(src.at(x + 1, y) - src.at(x, y)));
      gy = std::max(gy, std::fabs(src.at(x, y + 1) - src.at(x, y)));
    }
  }
  const float tol = (gx + gy) / 64.0f + 1e-5f;
  ASSERT_LT(tol, 0.01f);  // the bound is informative
  for (BackendKind kind : availableBackends()) {
    std::string why;
    auto backend = makeBackend(kind, &why);
    ASSERT_TRUE(backend) << why;
    for (const Image* map : {&maps.left, &maps.right}) {
      RemapParams p;
      const Image ours = runRemap(*backend, src, *map, p);
      const Image ref = cvRemap(src, *map, RemapBorder::Constant, 0.0f);
      float worst = 0;
      int compared = 0;
      for (int y = 0; y < kRemapH; ++y) {
        for (int x = 0; x < kRemapW; ++x) {
          const float sx = map->at(x, y, 0), sy = map->at(x, y, 1);
          if (sx < 1 || sy < 1 || sx > kRemapW - 2 || sy > kRemapH - 2) continue;
          worst = std::max(worst, std::fabs(ours.at(x, y) - ref.at(x, y)));
          ++compared;
        }
      }
      EXPECT_GT(compared, kRemapW * kRemapH / 2);
      EXPECT_LE(worst, tol) << toString(kind);
      std::printf("[ info ] %s rectification vs cv::remap: %.2e (bound %.2e, %d px)\n", toString(kind), worst,
                  tol, compared);
    }
  }
}

TEST(RemapOpenCV, RectificationMapsFollowTheCameraModel) {
  // Rectified pixel (x, y) looks along R^T newK^-1 (x, y, 1); the map holds
  // where that ray lands in the original, distorted image.
  const geometry::StereoRig rig = smallRectifiedRig();
  const geometry::RectificationMaps maps = geometry::rectificationMaps(rig);
  double worst = 0;
  for (int v = 0; v < 2; ++v) {
    const geometry::Intrinsics& cam = v == 0 ? rig.left : rig.right;
    const Eigen::Matrix3d R = v == 0 ? rig.R1 : rig.R2;
    const Eigen::Matrix3d newK = (v == 0 ? rig.P1 : rig.P2).leftCols<3>();
    const Image& map = v == 0 ? maps.left : maps.right;
    for (int y = 0; y < kRemapH; y += 7) {
      for (int x = 0; x < kRemapW; x += 9) {
        const Eigen::Vector3d ray = R.transpose() * newK.inverse() * Eigen::Vector3d(x, y, 1);
        if (ray.z() <= 0) continue;
        const Eigen::Vector2d want = geometry::normalizedToPixel(cam, ray.head<2>() / ray.z());
        worst = std::max(worst, (want - Eigen::Vector2d(map.at(x, y, 0), map.at(x, y, 1))).norm());
      }
    }
  }
  EXPECT_LE(worst, 1e-3);  // float maps
  // Undistortion alone: the map of the principal point is the principal point.
  const Image u = geometry::undistortMap(rig.left);
  EXPECT_EQ(u.width(), kRemapW);
  const int px = static_cast<int>(rig.left.K(0, 2)), py = static_cast<int>(rig.left.K(1, 2));
  const Eigen::Vector2d want =
      geometry::normalizedToPixel(rig.left, Eigen::Vector2d((px - rig.left.K(0, 2)) / rig.left.K(0, 0),
                                                            (py - rig.left.K(1, 2)) / rig.left.K(1, 1)));
  EXPECT_NEAR(u.at(px, py, 0), want.x(), 1e-3);
  EXPECT_NEAR(u.at(px, py, 1), want.y(), 1e-3);
}
