// Mirror calibration (Eqs. 4.3-4.8) on synthetic catadioptric set-ups:
// accuracy from an 8x6 grid with 0.2 px noise, the thesis' Gauss-Newton
// variant, per-frame re-runs, the grid labelling, and bad input.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <cmath>
#include <random>

#include "strand/error.hpp"
#include "strand/geometry/mirror_calibration.hpp"
#include "strand/tracking/mirror_tracker.hpp"

using namespace strand;
using namespace strand::geometry;

namespace {

constexpr double kDeg = M_PI / 180;

// A catadioptric set-up: camera, nominal mirror, and where the pattern sits.
struct CataRig {
  const char* name;
  Intrinsics camera;
  MirrorParams nominal;
  double standoff;  // pattern centre to mirror (mm)
  double spacing;   // grid pitch (mm)
};

// Jackson 2016 sec. 4.3: 1920x1080, 50 mm lens (5.86 um pixels: f = 8530 px),
// mirror at 45 deg with d = 3 sqrt(2) m, pattern ~0.3 m from the mirror. The
// 8x6 grid's 30 mm pitch makes it 210 mm long, ~300 px in the image.
CataRig thesisRig(double pitch = 30) {
  CataRig s{"thesis (camera 6 m away)", {}, {0, 45 * kDeg, 3000 * std::sqrt(2.0)}, 300, pitch};
  s.camera.K << 8530, 0, 960, 0, 8530, 540, 0, 0, 1;
  s.camera.width = 1920;
  s.camera.height = 1080;
  return s;
}

// A bench-top version: 1280x720, f = 1100 px, mirror 0.6 m away, pattern
// 0.15 m from it (20 mm pitch, ~300 px), mild lens distortion.
CataRig benchRig() {
  CataRig s{"bench (camera 0.6 m away)", {}, {0, 45 * kDeg, 300 * std::sqrt(2.0)}, 150, 20};
  s.camera.K << 1100, 0, 640, 0, 1100, 360, 0, 0, 1;
  s.camera.distortion = {-0.08, 0.05, 0.0005, -0.0003, 0};
  s.camera.width = 1280;
  s.camera.height = 720;
  return s;
}

struct Scene {
  MirrorParams truth;
  Pose pattern;  // pattern -> camera
  std::vector<Eigen::Vector3d> points;
  std::vector<Eigen::Vector2d> direct, mirrored;
};

// A random true mirror near the nominal one and a pattern standing across
// it (its plane contains n and the vertical, so both views see its face at
// about 45 deg), randomly tilted; pixels with Gaussian noise.
Scene makeScene(const CataRig& s, std::mt19937& rng, double noisePx, cv::Size grid = {8, 6}) {
  std::uniform_real_distribution<double> u(-1, 1);
  std::normal_distribution<double> noise(0, noisePx);
  Scene sc;
  sc.truth = {s.nominal.theta + 2 * kDeg * u(rng), s.nominal.phi + 3 * kDeg * u(rng),
              s.nominal.r * (1 + 0.05 * u(rng))};
  const Eigen::Vector3d n = mirrorNormal(sc.truth);
  // Pattern centre on a ray slightly left of the axis, `standoff` before the mirror.
  // A quarter of the half field left of the axis: the mirror image lands right of it.
  const double halfFov = std::atan(s.camera.width / (2 * s.camera.K(0, 0)));
  const Eigen::Vector3d ray =
      Eigen::Vector3d(std::tan(-0.25 * halfFov * (1 + 0.2 * u(rng))), 0.05 * u(rng), 1).normalized();
  const double standoff = s.standoff * (1 + 0.1 * u(rng));
  const Eigen::Vector3d centre = ray * ((sc.truth.r - standoff) / n.dot(ray));
  Eigen::Matrix3d R;
  const Eigen::Vector3d ex = (n - Eigen::Vector3d::UnitY() * n.y()).normalized();
  const Eigen::Vector3d ey = Eigen::Vector3d::UnitY();
  R.col(0) = ex;
  R.col(1) = ey;
  R.col(2) = ex.cross(ey);
  const Eigen::Matrix3d tilt = (Eigen::AngleAxisd(8 * kDeg * u(rng), Eigen::Vector3d::UnitX()) *
                                Eigen::AngleAxisd(8 * kDeg * u(rng), Eigen::Vector3d::UnitY()) *
                                Eigen::AngleAxisd(10 * kDeg * u(rng), Eigen::Vector3d::UnitZ()))
                                   .toRotationMatrix();
  sc.pattern.R = R * tilt;
  const Eigen::Vector3d half((grid.width - 1) * s.spacing / 2, (grid.height - 1) * s.spacing / 2, 0);
  sc.pattern.t = centre - sc.pattern.R * half;
  PatternSpec spec;
  spec.kind = PatternKind::Circles;
  spec.grid = grid;
  spec.spacing = s.spacing;
  sc.points = patternPoints(spec);
  const View real{s.camera, Pose{}};
  for (const auto& p : sc.points) {
    const Eigen::Vector3d X = sc.pattern.R * p + sc.pattern.t;
    sc.direct.push_back(projectPixel(real, X) + Eigen::Vector2d(noise(rng), noise(rng)));
    sc.mirrored.push_back(projectMirrored(s.camera, sc.truth, X) + Eigen::Vector2d(noise(rng), noise(rng)));
  }
  return sc;
}

double angleDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b)) / kDeg;
}

struct Accuracy {
  double maxAngle = 0, maxRelD = 0, sumAngle2 = 0, sumRelD2 = 0, maxRms = 0, maxCond = 0;
  int trials = 0, converged = 0, maxIter = 0;
  void add(const MirrorCalibration& c, const Scene& sc) {
    const double a = angleDeg(c.normal, mirrorNormal(sc.truth)),
                 d = std::abs(c.distance - sc.truth.r) / sc.truth.r;
    maxAngle = std::max(maxAngle, a);
    maxRelD = std::max(maxRelD, d);
    sumAngle2 += a * a;
    sumRelD2 += d * d;
    maxRms = std::max(maxRms, c.rms);
    maxCond = std::max(maxCond, c.conditionNumber);
    maxIter = std::max(maxIter, c.iterations);
    ++trials;
    converged += c.converged ? 1 : 0;
  }
  void print(const char* what) const {
    std::printf(
        "%s: %d trials, %d converged (<= %d iterations); n error RMS %.5f deg max %.5f deg; d error RMS "
        "%.4f%% "
        "max %.4f%%; max residual %.3f px; condition <= %.3g\n",
        what, trials, converged, maxIter, std::sqrt(sumAngle2 / trials), maxAngle,
        100 * std::sqrt(sumRelD2 / trials), 100 * maxRelD, maxRms, maxCond);
  }
};

}  // namespace

// Section 6: n within 0.1 deg and d within 0.1 % from an 8x6 grid with
// 0.2 px noise, from the nominal 45-degree start, at two scales. The
// distance is only as good as the pattern's apparent size (its scale), so the
// error falls as 1 / (grid size in pixels): see the sweep below.
TEST(MirrorCalibration, RecoversMirrorFrom8x6GridWithPointTwoPixelNoise) {
  for (const CataRig& s : {thesisRig(), benchRig()}) {
    std::mt19937 rng(41);
    Accuracy acc;
    for (int trial = 0; trial < 25; ++trial) {
      const Scene sc = makeScene(s, rng, 0.2);
      const MirrorCalibration c = calibrateMirror(s.camera, sc.points, sc.direct, sc.mirrored, s.nominal);
      acc.add(c, sc);
      EXPECT_TRUE(c.converged);
      // The residual is the noise (0.2 px less the fitted share).
      EXPECT_NEAR(c.rms, 0.2, 0.04);
    }
    acc.print(s.name);
    EXPECT_LT(acc.maxAngle, 0.1) << s.name;
    EXPECT_LT(acc.maxRelD, 0.001) << s.name;
    EXPECT_EQ(acc.converged, acc.trials);
  }
}

// The thesis' own procedure: pose from the direct view only, Gauss-Newton
// with a pseudo-inverse and step scale (Eq. 4.8). Reported; it converges,
// and the joint refinement is at least as accurate.
// How the accuracy at the thesis geometry depends on the grid pitch and the
// detection noise (reported; the bound is asserted above at 30 mm, 0.2 px).
TEST(MirrorCalibration, AccuracyAgainstPitchAndNoise) {
  for (double pitch : {15.0, 20.0, 30.0}) {
    for (double noise : {0.1, 0.2, 0.5}) {
      const CataRig s = thesisRig(pitch);
      std::mt19937 rng(49);
      Accuracy acc;
      for (int trial = 0; trial < 25; ++trial) {
        const Scene sc = makeScene(s, rng, noise);
        acc.add(calibrateMirror(s.camera, sc.points, sc.direct, sc.mirrored, s.nominal), sc);
      }
      char what[120];
      std::snprintf(what, sizeof what, "thesis geometry, pitch %.0f mm, noise %.1f px", pitch, noise);
      acc.print(what);
      EXPECT_EQ(acc.converged, acc.trials);
      // First-order: errors scale with noise / pitch; loose sanity bound.
      EXPECT_LT(std::sqrt(acc.sumRelD2 / acc.trials), 0.001 * (noise / 0.2) * (30 / pitch) * 2);
    }
  }
}

TEST(MirrorCalibration, ThesisGaussNewtonVariantConverges) {
  for (const CataRig& s : {thesisRig(), benchRig()}) {
    for (double lambda : {1.0, 0.5}) {
      std::mt19937 rng(42);
      Accuracy gn;
      MirrorCalibrationOptions o;
      o.solver = MirrorSolver::GaussNewton;
      o.refinePose = false;
      o.stepScale = lambda;
      o.maxIterations = 200;
      for (int trial = 0; trial < 25; ++trial) {
        const Scene sc = makeScene(s, rng, 0.2);
        const MirrorCalibration c =
            calibrateMirror(s.camera, sc.points, sc.direct, sc.mirrored, s.nominal, o);
        EXPECT_TRUE(c.converged) << s.name << " lambda " << lambda;
        gn.add(c, sc);
      }
      char what[160];
      std::snprintf(what, sizeof what, "%s, Gauss-Newton, direct-view pose, lambda %.1f", s.name, lambda);
      gn.print(what);
      EXPECT_EQ(gn.converged, gn.trials);
      // Its accuracy is bound by the same pattern scale as the joint fit.
      EXPECT_LT(gn.maxAngle, 0.1) << s.name;
      EXPECT_LT(gn.maxRelD, 0.001) << s.name;
    }
  }
}

TEST(MirrorCalibration, ClosedFormStartNeedsNoNominal) {
  const CataRig s = thesisRig();
  std::mt19937 rng(43);
  for (int trial = 0; trial < 10; ++trial) {
    const Scene sc = makeScene(s, rng, 0.2);
    const MirrorParams guess = estimateMirror(s.camera, sc.points, sc.direct, sc.mirrored);
    EXPECT_LT(angleDeg(mirrorNormal(guess), mirrorNormal(sc.truth)), 2.0);
    EXPECT_LT(std::abs(guess.r - sc.truth.r) / sc.truth.r, 0.05);
    const MirrorCalibration c = calibrateMirror(s.camera, sc.points, sc.direct, sc.mirrored);
    EXPECT_TRUE(c.converged);
    EXPECT_LT(angleDeg(c.normal, mirrorNormal(sc.truth)), 0.1);
    EXPECT_LT(std::abs(c.distance - sc.truth.r) / sc.truth.r, 0.001);
  }
}

TEST(MirrorCalibration, NoiseFreeDataIsFitExactly) {
  for (const CataRig& s : {thesisRig(), benchRig()}) {
    std::mt19937 rng(44);
    const Scene sc = makeScene(s, rng, 0.0);
    const MirrorCalibration c = calibrateMirror(s.camera, sc.points, sc.direct, sc.mirrored, s.nominal);
    EXPECT_TRUE(c.converged);
    EXPECT_LT(c.rms, 1e-6) << s.name;
    EXPECT_LT(angleDeg(c.normal, mirrorNormal(sc.truth)), 1e-6);
    EXPECT_LT(std::abs(c.distance - sc.truth.r), 1e-6 * sc.truth.r);
    EXPECT_LT((c.G - mirrorTransform(sc.truth)).norm(), 1e-4);
  }
}

TEST(MirrorCalibration, ResolvesTheMirroredGridLabelling) {
  const CataRig s = thesisRig();
  std::mt19937 rng(45);
  const Scene sc = makeScene(s, rng, 0.2);
  PatternSpec spec;
  spec.kind = PatternKind::Circles;
  spec.grid = {8, 6};
  spec.spacing = s.spacing;
  const auto perms = gridSymmetries(spec.grid);
  ASSERT_EQ(perms.size(), 4u);
  for (std::size_t k = 0; k < perms.size(); ++k) {
    // The finder hands back the mirrored grid in some other order.
    std::vector<Eigen::Vector2d> shuffled(sc.mirrored.size());
    for (std::size_t i = 0; i < shuffled.size(); ++i)
      shuffled[static_cast<std::size_t>(perms[k][i])] = sc.mirrored[i];
    int labelling = -1;
    const MirrorCalibration c =
        calibrateMirrorFromGrid(s.camera, spec, sc.direct, shuffled, s.nominal, {}, &labelling);
    EXPECT_EQ(labelling, static_cast<int>(k));
    EXPECT_LT(angleDeg(c.normal, mirrorNormal(sc.truth)), 0.1);
    EXPECT_LT(c.rms, 0.3);
  }
}

TEST(MirrorCalibration, TrackerReRunsEveryFrame) {
  // The mirror drifts slowly (a mount settling); each frame starts from the
  // last estimate and needs only a few iterations.
  const CataRig s = thesisRig();
  std::mt19937 rng(46);
  PatternSpec spec;
  spec.kind = PatternKind::Circles;
  spec.grid = {8, 6};
  spec.spacing = s.spacing;
  tracking::MirrorTracker tracker(s.camera, spec, s.nominal);
  Scene sc = makeScene(s, rng, 0.2);
  const MirrorParams start = sc.truth;
  std::normal_distribution<double> noise(0, 0.2);
  int firstIterations = 0;
  MirrorParams previous;
  for (int frame = 0; frame < 10; ++frame) {
    MirrorParams truth = start;
    truth.phi += 0.02 * kDeg * frame;
    truth.r += 0.5 * frame;
    std::vector<Eigen::Vector2d> direct, mirrored;
    for (const auto& p : sc.points) {
      const Eigen::Vector3d X = sc.pattern.R * p + sc.pattern.t;
      direct.push_back(projectPixel(View{s.camera, Pose{}}, X) + Eigen::Vector2d(noise(rng), noise(rng)));
      mirrored.push_back(projectMirrored(s.camera, truth, X) + Eigen::Vector2d(noise(rng), noise(rng)));
    }
    const MirrorCalibration& c = tracker.update(direct, mirrored);
    EXPECT_TRUE(c.converged);
    EXPECT_LT(angleDeg(c.normal, mirrorNormal(truth)), 0.1) << "frame " << frame;
    EXPECT_LT(std::abs(c.distance - truth.r) / truth.r, 0.001) << "frame " << frame;
    if (frame == 0) {
      firstIterations = c.iterations;
    } else {
      // Started from the previous frame's estimate.
      EXPECT_NEAR(c.initial.r, previous.r, 1e-9 * previous.r) << "frame " << frame;
      EXPECT_NEAR(c.initial.phi, previous.phi, 1e-12) << "frame " << frame;
      EXPECT_LE(c.iterations, std::max(firstIterations, 10)) << "frame " << frame;
    }
    previous = c.params;
  }
  EXPECT_TRUE(tracker.last().has_value());
}

TEST(MirrorCalibration, NonConvergenceIsReportedNotThrown) {
  const CataRig s = thesisRig();
  std::mt19937 rng(47);
  const Scene sc = makeScene(s, rng, 0.2);
  MirrorCalibrationOptions o;
  o.maxIterations = 1;
  const MirrorCalibration c = calibrateMirror(s.camera, sc.points, sc.direct, sc.mirrored, s.nominal, o);
  EXPECT_FALSE(c.converged);
  EXPECT_EQ(c.iterations, 1);
}

TEST(MirrorCalibration, BadInputIsAnError) {
  const CataRig s = thesisRig();
  std::mt19937 rng(48);
  const Scene sc = makeScene(s, rng, 0.2);
  auto expectError = [&](auto&& call, const std::string& mention) {
    try {
      call();
      ADD_FAILURE() << "expected an error mentioning '" << mention << "'";
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), ErrorCode::InvalidArgument) << e.what();
      EXPECT_NE(std::string(e.what()).find(mention), std::string::npos) << e.what();
    }
  };
  // Too few detections.
  const std::vector<Eigen::Vector3d> p3(sc.points.begin(), sc.points.begin() + 3);
  const std::vector<Eigen::Vector2d> d3(sc.direct.begin(), sc.direct.begin() + 3),
      m3(sc.mirrored.begin(), sc.mirrored.begin() + 3);
  expectError([&] { calibrateMirror(s.camera, p3, d3, m3, s.nominal); }, "too few pattern detections");
  expectError([&] { calibrateMirror(s.camera, sc.points, sc.direct, m3, s.nominal); }, "mirrored detections");
  // Coincident pattern points: no pose, no mirror.
  const std::vector<Eigen::Vector3d> same(8, Eigen::Vector3d(10, 10, 0));
  const std::vector<Eigen::Vector2d> sameD(8, sc.direct[0]), sameM(8, sc.mirrored[0]);
  expectError([&] { calibrateMirror(s.camera, same, sameD, sameM, s.nominal); }, "mirror calibration");
  // Collinear points (one row of the grid): the pose is ill-conditioned.
  std::vector<Eigen::Vector3d> row(sc.points.begin(), sc.points.begin() + 8);
  std::vector<Eigen::Vector2d> rowD(sc.direct.begin(), sc.direct.begin() + 8),
      rowM(sc.mirrored.begin(), sc.mirrored.begin() + 8);
  expectError([&] { calibrateMirror(s.camera, row, rowD, rowM, s.nominal); }, "mirror calibration");
  // A nominal mirror that puts the pattern's image behind the camera.
  expectError(
      [&] {
        calibrateMirror(s.camera, sc.points, sc.direct, sc.mirrored, MirrorParams{0, -45 * kDeg, 4243});
      },
      "behind the camera");
  // The "mirror" view is the direct view again: nothing to estimate.
  expectError([&] { calibrateMirror(s.camera, sc.points, sc.direct, sc.direct); }, "mirror");
  // Non-finite input, bad options.
  std::vector<Eigen::Vector2d> nanD = sc.direct;
  nanD[3].x() = std::nan("");
  expectError([&] { calibrateMirror(s.camera, sc.points, nanD, sc.mirrored, s.nominal); }, "not finite");
  MirrorCalibrationOptions o;
  o.stepScale = 0;
  expectError([&] { calibrateMirror(s.camera, sc.points, sc.direct, sc.mirrored, s.nominal, o); },
              "step scale");
  expectError(
      [&] {
        calibrateMirror(s.camera, sc.points, sc.direct, sc.mirrored, MirrorParams{0, 0.7, -5});
      },
      "r > 0");
}
