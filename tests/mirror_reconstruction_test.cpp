// Reconstruction through the real and the virtual camera at the thesis'
// geometry (camera ~6 m away, mirror at 45 deg, Jackson 2016 sec. 4.3-4.4):
// the error against image noise against the first-order covariance, and the
// LEGO test pattern moved through a volume as in Table 4.1.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <cmath>
#include <random>

#include "strand/geometry/mirror_calibration.hpp"

using namespace strand;
using namespace strand::geometry;

namespace {

constexpr double kDeg = M_PI / 180;

Intrinsics thesisCamera() {
  Intrinsics c;  // 1920x1080, 50 mm lens on 5.86 um pixels
  c.K << 8530, 0, 960, 0, 8530, 540, 0, 0, 1;
  c.width = 1920;
  c.height = 1080;
  return c;
}

// The thesis' nominal set-up perturbed (as built) and the pattern's working
// position ~0.3 m in front of the mirror.
struct Rig {
  Intrinsics camera = thesisCamera();
  MirrorParams nominal{0, 45 * kDeg, 3000 * std::sqrt(2.0)};
  MirrorParams truth{0.7 * kDeg, 44.2 * kDeg, 3000 * std::sqrt(2.0) * 1.02};
  Eigen::Vector3d workCentre() const {
    const Eigen::Vector3d n = mirrorNormal(truth);
    const Eigen::Vector3d ray = Eigen::Vector3d(std::tan(-1.6 * kDeg), 0, 1).normalized();
    return ray * ((truth.r - 300) / n.dot(ray));
  }
  // A plane containing n and the vertical: both views see it at ~45 deg.
  Eigen::Matrix3d facing() const {
    const Eigen::Vector3d n = mirrorNormal(truth);
    const Eigen::Vector3d ex = (n - Eigen::Vector3d::UnitY() * n.y()).normalized(),
                          ey = Eigen::Vector3d::UnitY();
    Eigen::Matrix3d R;
    R << ex, ey, ex.cross(ey);
    return R;
  }
};

// Rigid fit q ~ R p + t (Kabsch); returns the RMS residual.
double rigidFitRms(const std::vector<Eigen::Vector3d>& p, const std::vector<Eigen::Vector3d>& q) {
  Eigen::Vector3d cp = Eigen::Vector3d::Zero(), cq = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < p.size(); ++i) {
    cp += p[i];
    cq += q[i];
  }
  cp /= double(p.size());
  cq /= double(q.size());
  Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
  for (std::size_t i = 0; i < p.size(); ++i) H += (p[i] - cp) * (q[i] - cq).transpose();
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(H, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
  D(2, 2) = (svd.matrixV() * svd.matrixU().transpose()).determinant() < 0 ? -1 : 1;
  const Eigen::Matrix3d R = svd.matrixV() * D * svd.matrixU().transpose();
  double ss = 0;
  for (std::size_t i = 0; i < p.size(); ++i) ss += (R * (p[i] - cp) - (q[i] - cq)).squaredNorm();
  return std::sqrt(ss / double(p.size()));
}

// First-order expected squared residual of that fit: tr((I - H) Sigma), with
// H the projector onto the fit's 6 linearised degrees of freedom.
double predictedFitMeanSquare(const std::vector<Eigen::Vector3d>& q,
                              const std::vector<Eigen::Matrix3d>& cov) {
  const int n = static_cast<int>(q.size());
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const auto& x : q) c += x;
  c /= n;
  Eigen::MatrixXd A(3 * n, 6), S = Eigen::MatrixXd::Zero(3 * n, 3 * n);
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d d = q[std::size_t(i)] - c;
    Eigen::Matrix3d sk;
    sk << 0, -d.z(), d.y(), d.z(), 0, -d.x(), -d.y(), d.x(), 0;
    A.block<3, 3>(3 * i, 0) = -sk;
    A.block<3, 3>(3 * i, 3) = Eigen::Matrix3d::Identity();
    S.block<3, 3>(3 * i, 3 * i) = cov[std::size_t(i)];
  }
  const Eigen::MatrixXd H = A * (A.transpose() * A).inverse() * A.transpose();
  return ((Eigen::MatrixXd::Identity(3 * n, 3 * n) - H) * S).trace() / n;
}

// The calibration grid (8x6, 30 mm pitch) and its noisy detections.
MirrorCalibration calibrate(const Rig& rig, std::mt19937& rng, double noisePx) {
  std::normal_distribution<double> noise(0, noisePx);
  PatternSpec spec;
  spec.kind = PatternKind::Circles;
  spec.grid = {8, 6};
  spec.spacing = 30;
  const auto pts = patternPoints(spec);
  const Eigen::Matrix3d R =
      rig.facing() * Eigen::AngleAxisd(5 * kDeg, Eigen::Vector3d::UnitX()).toRotationMatrix();
  const Eigen::Vector3d t = rig.workCentre() + Eigen::Vector3d(0, -80, 0) - R * Eigen::Vector3d(105, 75, 0);
  std::vector<Eigen::Vector2d> direct, mirrored;
  for (const auto& p : pts) {
    const Eigen::Vector3d X = R * p + t;
    direct.push_back(projectPixel(View{rig.camera, Pose{}}, X) + Eigen::Vector2d(noise(rng), noise(rng)));
    mirrored.push_back(projectMirrored(rig.camera, rig.truth, X) + Eigen::Vector2d(noise(rng), noise(rng)));
  }
  return calibrateMirror(rig.camera, pts, direct, mirrored, rig.nominal);
}

}  // namespace

// Section 6: triangulation error against image noise matches the
// first-order covariance, through the real and the virtual camera.
TEST(MirrorReconstruction, ErrorMatchesFirstOrderCovariance) {
  const Rig rig;
  const std::vector<View> views{View{rig.camera, Pose{}}, virtualView(rig.camera, rig.truth)};
  const Eigen::Vector3d X = rig.workCentre();
  std::mt19937 rng(51);
  for (double sigma : {0.1, 0.5, 1.0}) {
    const Eigen::Matrix3d cov = triangulationCovariance(views, X, sigma);
    std::normal_distribution<double> noise(0, sigma);
    const Eigen::Vector2d a = projectPixel(views[0], X), b = projectPixel(views[1], X);
    double sq = 0, maha = 0;
    const int samples = 3000;
    for (int k = 0; k < samples; ++k) {
      const TriangulatedPoint t =
          reconstructCatadioptric(rig.camera, rig.truth, a + Eigen::Vector2d(noise(rng), noise(rng)),
                                  b + Eigen::Vector2d(noise(rng), noise(rng)));
      const Eigen::Vector3d e = t.X - X;
      sq += e.squaredNorm();
      maha += e.dot(cov.inverse() * e);
    }
    std::printf(
        "catadioptric, sigma %.1f px: RMS 3-D error %.4f mm, first-order %.4f mm, mean Mahalanobis^2 %.3f\n",
        sigma, std::sqrt(sq / samples), std::sqrt(cov.trace()), maha / samples);
    EXPECT_NEAR(std::sqrt(sq / samples) / std::sqrt(cov.trace()), 1.0, 0.06);
    EXPECT_NEAR(maha / samples, 3.0, 0.25);
  }
}

// Section 6 / Table 4.1: the LEGO test pattern (a 48.0 x 67.2 mm face of
// 8 x 9.6 mm bricks with 3 black bricks, tracked by their centres) moved by
// an XYZ stage through a 50 mm cube in front of the mirror; each frame's 3
// reconstructed centres are fitted with an SE(3) transform to the known
// pattern and the RMS residual reported as in Table 4.1. The mirror is
// calibrated first from an 8x6 grid with 0.2 px noise; the bricks' centres
// carry `sigma` px of noise.
TEST(MirrorReconstruction, LegoPatternThroughAVolume) {
  const Rig rig;
  // Centres of the black bricks (columns of 8 mm, rows of 9.6 mm).
  const std::vector<Eigen::Vector3d> pattern{{4, 4.8, 0}, {44, 33.6, 0}, {20, 62.4, 0}};
  const Eigen::Matrix3d R = rig.facing();
  const Eigen::Vector3d centre = rig.workCentre() - R * Eigen::Vector3d(24, 33.6, 0);
  for (double sigma : {0.1, 0.2, 0.5}) {
    std::mt19937 rng(52);
    std::uniform_real_distribution<double> stage(-25, 25);
    std::normal_distribution<double> noise(0, sigma);
    const int calibrations = 5, frames = 400;
    double sumRms = 0, sumRms2 = 0, maxRms = 0, sumPred = 0, sumAbs2 = 0;
    for (int c = 0; c < calibrations; ++c) {
      const MirrorCalibration cal = calibrate(rig, rng, 0.2);
      ASSERT_TRUE(cal.converged);
      const std::vector<View> calViews{View{rig.camera, Pose{}}, virtualView(rig.camera, cal.params)};
      for (int f = 0; f < frames; ++f) {
        const Eigen::Vector3d t = centre + Eigen::Vector3d(stage(rng), stage(rng), stage(rng));
        std::vector<Eigen::Vector3d> truth, recon;
        std::vector<Eigen::Matrix3d> cov;
        for (const auto& p : pattern) {
          const Eigen::Vector3d X = R * p + t;
          const Eigen::Vector2d a =
              projectPixel(View{rig.camera, Pose{}}, X) + Eigen::Vector2d(noise(rng), noise(rng));
          const Eigen::Vector2d b =
              projectMirrored(rig.camera, rig.truth, X) + Eigen::Vector2d(noise(rng), noise(rng));
          const TriangulatedPoint tp = reconstructCatadioptric(rig.camera, cal.params, a, b);
          truth.push_back(X);
          recon.push_back(tp.X);
          cov.push_back(triangulationCovariance(calViews, tp.X, sigma));
          sumAbs2 += (tp.X - X).squaredNorm();
        }
        const double rms = rigidFitRms(pattern, recon);
        sumRms += rms;
        sumRms2 += rms * rms;
        maxRms = std::max(maxRms, rms);
        sumPred += predictedFitMeanSquare(recon, cov);
      }
    }
    const double n = calibrations * frames;
    const double mean = sumRms / n, var = sumRms2 / n - mean * mean;
    const double predicted = std::sqrt(sumPred / n), measured = std::sqrt(sumRms2 / n);
    std::printf(
        "LEGO pattern, %d frames, %.1f px brick noise: mean RMS %.3f mm, variance %.2e mm^2, max %.3f mm; "
        "RMS of RMS %.3f mm vs first-order %.3f mm; absolute 3-D error RMS %.3f mm "
        "(thesis Table 4.1: 0.20 / 0.36 / 0.81 mm dry / full / half water)\n",
        static_cast<int>(n), sigma, mean, var, maxRms, measured, predicted, std::sqrt(sumAbs2 / (3 * n)));
    // Residuals are the detection noise seen through the geometry: the
    // fit's first-order prediction holds (the mirror's own calibration error
    // is a near-rigid distortion that the SE(3) fit absorbs).
    EXPECT_NEAR(measured / predicted, 1.0, 0.15) << "sigma " << sigma;
    if (sigma <= 0.2) {
      EXPECT_LT(mean, 0.20) << "should match the thesis' dry result at <= 0.2 px";
    }
  }
}
