// The needle insertion kinematics (Chen §4.1.1, Eqs. 4.1–4.3, 4.6): the
// forward map and its inverse, the robust offline calibration, the online
// correction from agreeing detectors, and the calibration / feedback files.
#include <gtest/gtest.h>

#include <unistd.h>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>

#include "strand/error.hpp"
#include "strand/tracking/needle/kinematics.hpp"
#include "strand/tracking/needle/kinematics_calibration.hpp"
#include "strand/tracking/needle/kinematics_correction.hpp"
#include "strand/tracking/needle/kinematics_io.hpp"

using namespace strand;
using namespace strand::tracking::needle;

namespace {

constexpr double kDeg = M_PI / 180.0;

// A mechanism whose centre of rotation sits above and left of a 503x510 image.
KinematicParams truthParams() {
  KinematicParams p;
  p.p_l = 4.0;
  p.l_off = 60.0;
  p.p_theta = 1.02;
  p.theta_off = 5.0;
  p.x_scale = 1.0;
  p.y_scale = 0.95;
  p.x_off = 40.0;
  p.y_off = 30.0;
  return p;
}

// The sweep of the water-bath calibration: 8 lengths x 8 angles.
std::vector<ActuatorFeedback> sweep() {
  std::vector<ActuatorFeedback> out;
  for (int i = 0; i < 8; ++i)
    for (int j = 0; j < 8; ++j) out.push_back({20.0 + 60.0 * i / 7.0, 10.0 + 40.0 * j / 7.0});
  return out;
}

// A per-process temporary folder for the file tests, removed at exit.
std::filesystem::path tempDir() {
  struct Folder {
    std::filesystem::path path =
        std::filesystem::temp_directory_path() / ("strand-needle-kin-" + std::to_string(::getpid()));
    Folder() { std::filesystem::create_directories(path); }
    ~Folder() {
      std::error_code ignored;
      std::filesystem::remove_all(path, ignored);
    }
  };
  static const Folder folder;
  return folder.path;
}

std::string writeText(const std::string& name, const std::string& text) {
  const auto path = (tempDir() / name).string();
  std::ofstream(path) << text;
  return path;
}

// Runs f, expecting a strand::Error with `code` whose message contains every
// one of `parts`.
template <class F>
void expectError(F f, ErrorCode code, std::initializer_list<std::string> parts) {
  try {
    f();
    FAIL() << "no error thrown";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), code) << e.what();
    const std::string text = std::string(e.what()) + " " + e.context();
    for (const auto& p : parts)
      EXPECT_NE(text.find(p), std::string::npos) << "'" << p << "' not in: " << text;
  }
}

}  // namespace

TEST(NeedleKinematics, ForwardThenInverseIsTheIdentity) {
  const KinematicParams p = truthParams();
  for (const auto& f : sweep()) {
    const ActuatorFeedback back = inverseKinematics(p, forwardKinematics(p, f));
    EXPECT_NEAR(back.length_mm, f.length_mm, 1e-9);
    EXPECT_NEAR(back.angle_deg, f.angle_deg, 1e-9);
  }
  for (const Eigen::Vector2d& tip :
       {Eigen::Vector2d(100, 80), Eigen::Vector2d(300, 400), Eigen::Vector2d(20, 200)})
    EXPECT_LT((forwardKinematics(p, inverseKinematics(p, tip)) - tip).norm(), 1e-9);
}

TEST(NeedleKinematics, ForwardMatchesEquations41And42) {
  const KinematicParams p = truthParams();
  const Eigen::Vector2d tip = forwardKinematics(p, {50.0, 30.0});
  const double r = 4.0 * 50.0 + 60.0, a = (1.02 * 30.0 + 5.0) * kDeg;
  EXPECT_NEAR(tip.x(), r * std::cos(a) * 1.0 - 40.0, 1e-12);
  EXPECT_NEAR(tip.y(), r * std::sin(a) * 0.95 - 30.0, 1e-12);
}

TEST(NeedleKinematics, KinematicLineStartsOnTheEntryRowAndEndsAtTheTip) {
  KinematicParams p = truthParams();
  p.y_scale = 1.0;  // equal scales: the image angle is p_theta theta + theta_off
  const ActuatorFeedback f{40.0, 35.0};
  EXPECT_NEAR(kinematicImageAngle(p, f), (1.02 * 35.0 + 5.0) * kDeg, 1e-12);
  const NeedleLine line = kinematicLine(p, f, 12.0);
  EXPECT_NEAR(line.entry.y(), 12.0, 1e-9);
  EXPECT_LT((line.tip() - forwardKinematics(p, f)).norm(), 1e-9);
  EXPECT_GT(line.length, 0.0);
}

TEST(NeedleKinematics, ParamsValidateNamesTheField) {
  KinematicParams p = truthParams();
  p.p_theta = 0.0;
  expectError([&] { p.validate(); }, ErrorCode::InvalidArgument, {"p_theta"});
  p = truthParams();
  p.y_off = NAN;
  expectError([&] { p.validate(); }, ErrorCode::InvalidArgument, {"y_off"});
}

// Noisy tips (0.5 px per axis) with 15 % gross outliers (30–80 px): the Cauchy
// fit recovers the parameters and reports an inlier residual at the noise
// level; plain least squares on the same data does not.
TEST(NeedleKinematics, CalibrationRecoversKnownParametersFromNoisyTipsWithOutliers) {
  const KinematicParams truth = truthParams();
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 0.5);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<CalibrationSample> samples;
  std::vector<bool> outlier;
  for (const auto& f : sweep()) {
    Eigen::Vector2d tip = forwardKinematics(truth, f) + Eigen::Vector2d(noise(rng), noise(rng));
    const bool bad = unit(rng) < 0.15;
    if (bad) {
      const double a = 2 * M_PI * unit(rng), d = 30.0 + 50.0 * unit(rng);
      tip += d * Eigen::Vector2d(std::cos(a), std::sin(a));
    }
    samples.push_back({f, tip});
    outlier.push_back(bad);
  }
  KinematicParams start;  // design values, off by several pixels and degrees
  start.p_l = 3.6;
  start.l_off = 45.0;
  start.p_theta = 1.0;
  start.theta_off = 0.0;
  start.x_off = 25.0;
  start.y_off = 15.0;

  const KinematicCalibration fit = calibrateKinematics(samples, start);
  const KinematicParams& p = fit.params;
  EXPECT_NEAR(p.p_l, truth.p_l, 0.02);
  EXPECT_NEAR(p.l_off, truth.l_off, 1.5);
  EXPECT_NEAR(p.p_theta, truth.p_theta, 0.005);
  EXPECT_NEAR(p.theta_off, truth.theta_off, 0.2);
  EXPECT_EQ(p.x_scale, 1.0);  // the gauge
  EXPECT_NEAR(p.y_scale, truth.y_scale, 0.005);
  EXPECT_NEAR(p.x_off, truth.x_off, 1.5);
  EXPECT_NEAR(p.y_off, truth.y_off, 1.5);
  // The residual is reported, per sample and as the inlier RMS, at most the
  // noise actually drawn (the fit absorbs some of it) and below 1 px.
  ASSERT_EQ(fit.residuals.size(), samples.size());
  double noiseSum = 0;
  int noiseCount = 0;
  for (std::size_t i = 0; i < samples.size(); ++i)
    if (!outlier[i]) {
      noiseSum += (forwardKinematics(truth, samples[i].feedback) - samples[i].tip).squaredNorm();
      ++noiseCount;
    }
  const double noiseRms = std::sqrt(noiseSum / noiseCount);
  std::printf("calibration: inlier RMS %.3f px (noise drawn %.3f px), %d inliers of %zu\n", fit.rmsInlier,
              noiseRms, fit.inliers, samples.size());
  EXPECT_LE(fit.rmsInlier, noiseRms);
  EXPECT_LT(fit.rmsInlier, 1.0);
  for (std::size_t i = 0; i < samples.size(); ++i)
    if (outlier[i]) {
      EXPECT_FALSE(fit.inlier[i]) << "outlier " << i << " taken as an inlier";
    }
  EXPECT_GE(fit.inliers, static_cast<int>(0.8 * samples.size()));

  CalibrationOptions huber;
  huber.loss = RobustLoss::Huber;
  huber.lossScale = 1.345;
  const KinematicCalibration hub = calibrateKinematics(samples, start, huber);
  EXPECT_NEAR(hub.params.x_off, truth.x_off, 3.0);
  EXPECT_NEAR(hub.params.y_off, truth.y_off, 3.0);
  EXPECT_NEAR(hub.params.theta_off, truth.theta_off, 0.5);

  CalibrationOptions plain;
  plain.loss = RobustLoss::LeastSquares;
  const KinematicCalibration ls = calibrateKinematics(samples, start, plain);
  EXPECT_GT(std::abs(ls.params.x_off - truth.x_off) + std::abs(ls.params.y_off - truth.y_off),
            std::abs(p.x_off - truth.x_off) + std::abs(p.y_off - truth.y_off));
}

TEST(NeedleKinematics, CalibrationNeedsEightSamples) {
  std::vector<CalibrationSample> few(7, {{30.0, 20.0}, {100.0, 100.0}});
  expectError([&] { calibrateKinematics(few, truthParams()); }, ErrorCode::InvalidArgument, {"8 samples"});
}

namespace {

// One insertion: the angle sweeps 30 -> 50 degrees while the needle goes in;
// the primary detector sees the true line with 0.7 px noise, the secondary
// with 1.5 px, and every 10th frame the secondary is 40 px off (so the pair
// fails the agreement test).
std::vector<DetectionPair> insertion(const KinematicParams& truth, int frames, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, 1.0);
  std::vector<DetectionPair> out;
  for (int i = 0; i < frames; ++i) {
    const ActuatorFeedback f{20.0 + 40.0 * i / frames, 30.0 + 20.0 * i / frames};
    const NeedleLine line = kinematicLine(truth, f, 0.0);
    DetectionPair pair{i / 30.0, f, line, line};
    pair.primary.entry += 0.7 * Eigen::Vector2d(noise(rng), noise(rng));
    pair.primary.length += 0.7 * noise(rng);
    pair.primary.angle += 0.3 * kDeg * noise(rng);
    pair.secondary.entry += 1.5 * Eigen::Vector2d(noise(rng), noise(rng));
    pair.secondary.length += (i % 10 == 9 ? 40.0 : 0.0) + 1.5 * noise(rng);
    pair.secondary.angle += 0.5 * kDeg * noise(rng);
    out.push_back(pair);
  }
  return out;
}

double meanTipError(const KinematicParams& p, const KinematicParams& truth) {
  double sum = 0;
  const auto fs = sweep();
  for (const auto& f : fs) sum += (forwardKinematics(p, f) - forwardKinematics(truth, f)).norm();
  return sum / static_cast<double>(fs.size());
}

}  // namespace

TEST(NeedleKinematics, OnlineCorrectionHalvesAWrongOffsetsError) {
  const KinematicParams truth = truthParams();
  KinematicParams calibrated = truth;  // a calibration that is off, as after skin puncture
  calibrated.x_off += 12.0;
  calibrated.y_off -= 8.0;
  calibrated.theta_off += 1.5;
  KinematicsCorrector corrector(calibrated);
  std::size_t accepted = 0;
  const auto pairs = insertion(truth, 90, 3);
  for (std::size_t i = 0; i < pairs.size(); ++i) {
    const bool ok = corrector.add(pairs[i]);
    accepted += ok ? 1 : 0;
    if (i % 10 == 9) {
      EXPECT_FALSE(ok) << "frame " << i << ": the detectors disagree by 40 px";
    }
  }
  EXPECT_GE(accepted, 75u);  // nearly all of the 81 agreeing frames
  EXPECT_EQ(corrector.rejected(), pairs.size() - accepted);
  EXPECT_EQ(corrector.history().size(), accepted - 4u);  // one refit per accepted pair from the 5th
  EXPECT_EQ(corrector.history().back().samples, 30u);

  // The corrected parameters over time (the trackers' loop reports these).
  for (std::size_t i = 0; i < corrector.history().size(); i += 12) {
    const CorrectedParams& h = corrector.history()[i];
    std::printf("t %.2f s: x_off %.2f y_off %.2f l_off %.2f theta_off %.3f (window %zu)\n", h.t,
                h.params.x_off, h.params.y_off, h.params.l_off, h.params.theta_off, h.samples);
  }
  const KinematicParams& c = corrector.params();
  std::printf(
      "final: x_off %.2f y_off %.2f l_off %.2f theta_off %.3f; truth 40 30 60 5; mean tip error %.2f -> %.2f "
      "px\n",
      c.x_off, c.y_off, c.l_off, c.theta_off, meanTipError(calibrated, truth), meanTipError(c, truth));
  EXPECT_LT(std::abs(c.x_off - truth.x_off), 0.5 * 12.0);
  EXPECT_LT(std::abs(c.y_off - truth.y_off), 0.5 * 8.0);
  EXPECT_LT(std::abs(c.theta_off - truth.theta_off), 0.5 * 1.5);
  EXPECT_LT(meanTipError(c, truth), 0.5 * meanTipError(calibrated, truth));
  // The four other parameters are not touched.
  EXPECT_EQ(c.p_l, calibrated.p_l);
  EXPECT_EQ(c.p_theta, calibrated.p_theta);
  EXPECT_EQ(c.x_scale, calibrated.x_scale);
  EXPECT_EQ(c.y_scale, calibrated.y_scale);
}

TEST(NeedleKinematics, CorrectionPenaltyHoldsTheCalibratedValues) {
  const KinematicParams truth = truthParams();
  KinematicParams calibrated = truth;
  calibrated.x_off += 12.0;
  CorrectionOptions stiff;
  stiff.penaltyWeight = 1e8;  // Δp dominates Eq. 4.6
  KinematicsCorrector corrector(calibrated, stiff);
  for (const auto& pair : insertion(truth, 60, 4)) corrector.add(pair);
  EXPECT_NEAR(corrector.params().x_off, calibrated.x_off, 0.01);
}

TEST(NeedleKinematics, DetectorsDisagreeingOnTheAngleFailTheTest) {
  const NeedleLine a{{10, 0}, 45 * kDeg, 100};
  NeedleLine b = a;
  CorrectionOptions o;
  EXPECT_TRUE(detectionsAgree({0, {}, a, b}, o));
  b.angle += 9 * kDeg;
  b.entry = a.tip() - b.length * b.direction();  // same tip, angle 9 degrees off
  EXPECT_FALSE(detectionsAgree({0, {}, a, b}, o));
  o.maxAngleDifference = 10;
  EXPECT_TRUE(detectionsAgree({0, {}, a, b}, o));
}

TEST(NeedleKinematicsFiles, CalibrationYamlRoundTrips) {
  const std::string path = (tempDir() / "kinematics.yaml").string();
  writeKinematicParams(path, truthParams());
  const KinematicParams back = readKinematicParams(path);
  EXPECT_EQ(back.toVector(), truthParams().toVector());
}

TEST(NeedleKinematicsFiles, CalibrationYamlMissingAFieldNamesFileAndField) {
  const std::string path = writeText("missing.yaml",
                                     "%YAML:1.0\n---\np_l: 4.\nl_off: 60.\np_theta: 1.02\ntheta_off: 5.\n"
                                     "x_scale: 1.\ny_scale: 0.95\nx_off: 40.\n");
  expectError([&] { readKinematicParams(path); }, ErrorCode::Io, {"missing.yaml", "y_off", "missing"});
  const std::string text = writeText("text.yaml", "%YAML:1.0\n---\np_l: four\n");
  expectError([&] { readKinematicParams(text); }, ErrorCode::Io, {"text.yaml", "p_l"});
  expectError([&] { readKinematicParams((tempDir() / "absent.yaml").string()); }, ErrorCode::Io,
              {"absent.yaml", "no such file"});
}

TEST(NeedleKinematicsFiles, HostileFilesAreRefusedBeforeParsing) {
  // A folder, and a nesting deep enough to overflow OpenCV's recursive parser.
  const std::string dir = (tempDir() / "a-folder.yaml").string();
  std::filesystem::create_directories(dir);
  expectError([&] { readKinematicParams(dir); }, ErrorCode::Io, {"a-folder.yaml", "is a directory"});
  expectError([&] { readFeedbackCsv(dir); }, ErrorCode::Io, {"a-folder.yaml", "is a directory"});
  const std::string deep = writeText(
      "deep.yaml", "%YAML:1.0\n---\np_l: " + std::string(5000, '[') + std::string(5000, ']') + "\n");
  EXPECT_THROW(readKinematicParams(deep), Error);
}

TEST(NeedleKinematicsFiles, FeedbackCsvRoundTripsInAnyColumnOrder) {
  const std::string path = (tempDir() / "feedback.csv").string();
  const std::vector<FeedbackSample> samples = {{0.00, 0.004, {20.0, 45.0}}, {0.01, 0.013, {20.25, 45.0}}};
  writeFeedbackCsv(path, samples);
  const auto back = readFeedbackCsv(path);
  ASSERT_EQ(back.size(), 2u);
  EXPECT_EQ(back[1].tCapture, 0.01);
  EXPECT_EQ(back[1].tArrival, 0.013);
  EXPECT_EQ(back[1].feedback.length_mm, 20.25);
  const std::string shuffled =
      writeText("order.csv", "angle_deg,t_arrival,extra,length_mm,t_capture\n45,0.5,x,21,0.4\n");
  const auto one = readFeedbackCsv(shuffled);
  ASSERT_EQ(one.size(), 1u);
  EXPECT_EQ(one[0].tCapture, 0.4);
  EXPECT_EQ(one[0].feedback.length_mm, 21.0);
  EXPECT_EQ(one[0].feedback.angle_deg, 45.0);
}

TEST(NeedleKinematicsFiles, FeedbackCsvErrorsNameFileLineAndField) {
  const std::string missing = writeText("nocol.csv", "t_capture,t_arrival,length_mm\n0,0,1\n");
  expectError([&] { readFeedbackCsv(missing); }, ErrorCode::Io, {"nocol.csv", "line 1", "angle_deg"});
  const std::string unsorted =
      writeText("unsorted.csv",
                "t_capture,t_arrival,length_mm,angle_deg\n0.00,0.01,1,45\n0.02,0.03,1,45\n0.01,0.04,1,45\n");
  expectError([&] { readFeedbackCsv(unsorted); }, ErrorCode::Io, {"unsorted.csv", "line 4", "t_capture"});
  const std::string nan =
      writeText("nan.csv", "t_capture,t_arrival,length_mm,angle_deg\n0.00,0.01,1,45\n0.01,0.02,nan,45\n");
  expectError([&] { readFeedbackCsv(nan); }, ErrorCode::Io, {"nan.csv", "line 3", "length_mm", "not finite"});
  const std::string word =
      writeText("word.csv", "t_capture,t_arrival,length_mm,angle_deg\n0.00,0.01,1,forty\n");
  expectError([&] { readFeedbackCsv(word); }, ErrorCode::Io,
              {"word.csv", "line 2", "angle_deg", "not a number"});
  const std::string shortRow =
      writeText("short.csv", "t_capture,t_arrival,length_mm,angle_deg\n0.00,0.01,1\n");
  expectError([&] { readFeedbackCsv(shortRow); }, ErrorCode::Io, {"short.csv", "line 2", "fields"});
  const std::string early =
      writeText("early.csv", "t_capture,t_arrival,length_mm,angle_deg\n0.05,0.01,1,45\n");
  expectError([&] { readFeedbackCsv(early); }, ErrorCode::Io, {"early.csv", "line 2", "t_arrival"});
}

// track-needle --tolerate-faults: faulty values are kept for the tracker to
// skip and report; the times that place a row must still be valid.
TEST(NeedleKinematicsFiles, KeptRowFaultsAreNaNAndTimesStillChecked) {
  const std::string nan = writeText(
      "keep.csv",
      "t_capture,t_arrival,length_mm,angle_deg\n0.00,0.01,1,45\n0.01,0.02,nan,45\n0.02,0.03,1,inf\n");
  const auto kept = readFeedbackCsv(nan, RowFaults::Keep);
  ASSERT_EQ(kept.size(), 3u);
  EXPECT_TRUE(std::isnan(kept[1].feedback.length_mm));
  EXPECT_TRUE(std::isnan(kept[2].feedback.angle_deg));
  EXPECT_EQ(kept[2].feedback.length_mm, 1.0);
  const std::string badTime =
      writeText("keep_time.csv", "t_capture,t_arrival,length_mm,angle_deg\n0.00,0.01,1,45\nnan,0.02,1,45\n");
  expectError([&] { readFeedbackCsv(badTime, RowFaults::Keep); }, ErrorCode::Io, {"line 3", "t_capture"});
  const std::string times = writeText("times.csv", "t\n0.1\n0.1\n0.05\nnan\n0.2\n");
  expectError([&] { readFrameTimesCsv(times); }, ErrorCode::Io, {"times.csv", "line 3", "not increasing"});
  const auto t = readFrameTimesCsv(times, RowFaults::Keep);
  ASSERT_EQ(t.size(), 5u);
  EXPECT_EQ(t[2], 0.05);
  EXPECT_TRUE(std::isnan(t[3]));
  expectError([&] { readFrameTimesCsv(writeText("word_t.csv", "t\nsoon\n"), RowFaults::Keep); },
              ErrorCode::Io, {"line 2", "not a finite number"});
}
