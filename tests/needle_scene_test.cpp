// The ultrasound needle sequence generator (eval/synthetic_ultrasound.hpp)
// and `strand synth-needle`: the truth tip on bright pixels, the truth on
// the true forward map (through the written files), the nominal
// calibration off by the documented amount, the 100 Hz delayed stream,
// pauses, read-back through the kinematics readers, bad options.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <vector>

#include "strand/error.hpp"
#include "strand/eval/synthetic_ultrasound.hpp"
#include "strand/io/json.hpp"
#include "strand/tracking/needle/kinematics_io.hpp"
#include "support/cli_fixture.hpp"

namespace strand::eval {
namespace {

namespace nd = tracking::needle;

NeedleSceneOptions smallOptions() {
  NeedleSceneOptions o;
  o.width = 128;
  o.height = 96;
  o.fps = 10.0;
  o.seed = 5;
  return o;
}

// Mean (or median) grey level of the pixels at distance [r0, r1) from p.
// The median of a ring is the tissue's: the shaft and its comet tail cross
// only a small part of it.
double ringLevel(const cv::Mat& image, const Eigen::Vector2d& p, double r0, double r1, bool median) {
  std::vector<double> values;
  for (int y = 0; y < image.rows; ++y)
    for (int x = 0; x < image.cols; ++x) {
      const double r = std::hypot(x - p.x(), y - p.y());
      if (r >= r0 && r < r1) values.push_back(image.at<std::uint8_t>(y, x));
    }
  if (values.empty()) return 0.0;
  if (median) {
    std::nth_element(values.begin(), values.begin() + static_cast<long>(values.size() / 2), values.end());
    return values[values.size() / 2];
  }
  double sum = 0;
  for (double v : values) sum += v;
  return sum / static_cast<double>(values.size());
}

TEST(NeedleScene, TruthTipIsBrighterThanItsSurroundingsWhenVisible) {
  const NeedleScene scene(smallOptions());
  int checked = 0;
  for (int frame = 0; frame < 40; frame += 3) {
    const NeedleFrameTruth t = scene.truth(frame);
    if (!t.tipVisible) continue;
    const cv::Mat image = scene.render(frame);
    ASSERT_EQ(image.type(), CV_8UC1);
    ASSERT_EQ(image.size(), cv::Size(128, 96));
    const double tip = ringLevel(image, t.tip, 0.0, 1.5, false);
    const double background = ringLevel(image, t.tip, 6.0, 10.0, true);
    EXPECT_GT(tip, background + 40.0) << "frame " << frame << " tip " << t.tip.transpose();
    ++checked;
  }
  EXPECT_GE(checked, 10);
}

TEST(NeedleScene, DeterministicFromTheSeed) {
  const NeedleScene a(smallOptions()), b(smallOptions());
  NeedleSceneOptions other = smallOptions();
  other.seed = 6;
  const NeedleScene c(other);
  EXPECT_EQ(cv::norm(a.render(7), b.render(7), cv::NORM_INF), 0.0);
  EXPECT_GT(cv::norm(a.render(7), c.render(7), cv::NORM_L1), 0.0);
}

TEST(NeedleScene, NominalCalibrationIsOffByTheDocumentedAmount) {
  const NeedleSceneOptions o = smallOptions();
  const NeedleScene scene(o);
  const double scale = 96.0 / 480.0;
  const nd::KinematicParams& t = scene.trueParams();
  const nd::KinematicParams& n = scene.nominalParams();
  EXPECT_NEAR(n.x_off - t.x_off, o.nominalXOffError * scale, 1e-12);
  EXPECT_NEAR(n.y_off - t.y_off, o.nominalYOffError * scale, 1e-12);
  EXPECT_NEAR(n.theta_off - t.theta_off, o.nominalThetaOffError, 1e-12);
  EXPECT_EQ(n.p_l, t.p_l);
  EXPECT_EQ(n.l_off, t.l_off);
  EXPECT_EQ(n.y_scale, t.y_scale);
  // The tip error: the offsets' shift plus the rotation by the angle error
  // of the (scaled) radius vector.
  const Eigen::Vector2d shift(-o.nominalXOffError * scale, -o.nominalYOffError * scale);
  for (double time : {0.0, 1.0, 2.5, 4.0}) {
    const nd::ActuatorFeedback f = scene.feedbackAt(time);
    const Eigen::Vector2d d = nd::forwardKinematics(n, f) - nd::forwardKinematics(t, f);
    const double radius = t.p_l * f.length_mm + t.l_off;
    const double rotation = radius * 2 * std::sin(o.nominalThetaOffError * std::numbers::pi / 360.0);
    EXPECT_LE((d - shift).norm(), rotation * 1.0 + 1e-9) << time;
    EXPECT_GE((d - shift).norm(), rotation * t.y_scale - 1e-9) << time;
    EXPECT_GT(d.norm(), 1.0) << "the nominal calibration must be visibly wrong";
  }
}

TEST(NeedleScene, StreamIsAt100HzAndArrivesLate) {
  const NeedleScene scene(smallOptions());
  const auto s = scene.feedbackStream(3.0);
  ASSERT_EQ(s.size(), 301u);
  for (std::size_t i = 0; i < s.size(); ++i) {
    EXPECT_NEAR(s[i].tCapture, static_cast<double>(i) * 0.01, 1e-12);
    EXPECT_GT(s[i].tArrival, s[i].tCapture);
    EXPECT_LE(s[i].tArrival - s[i].tCapture, 0.0071);
    EXPECT_NEAR(s[i].feedback.length_mm, scene.feedbackAt(s[i].tCapture).length_mm, 0.3);
  }
}

TEST(NeedleScene, PausesHaveZeroInsertionSpeed) {
  const NeedleScene scene(smallOptions());
  int pausedPairs = 0, movingPairs = 0;
  for (int frame = 0; frame + 1 < 40; ++frame) {
    const NeedleFrameTruth a = scene.truth(frame), b = scene.truth(frame + 1);
    if (a.paused && b.paused) {
      EXPECT_EQ(a.feedback.length_mm, b.feedback.length_mm) << frame;
      EXPECT_EQ(scene.insertionSpeedMm(a.t), 0.0);
      ++pausedPairs;
    } else if (!a.paused && !b.paused) {
      EXPECT_GT(b.feedback.length_mm - a.feedback.length_mm, 0.1) << frame;
      EXPECT_GT(scene.insertionSpeedMm(a.t), 0.0);
      ++movingPairs;
    }
  }
  EXPECT_GE(pausedPairs, 3);
  EXPECT_GE(movingPairs, 10);
}

TEST(NeedleScene, BadOptionsAreRejected) {
  NeedleSceneOptions o = smallOptions();
  o.width = 32;
  EXPECT_THROW(NeedleScene{o}, Error);
  o = smallOptions();
  o.fps = 0;
  EXPECT_THROW(NeedleScene{o}, Error);
  o = smallOptions();
  o.curvature = -1;
  EXPECT_THROW(NeedleScene{o}, Error);
}

class SynthNeedleCli : public test::CliFixture {
 protected:
  SynthNeedleCli() : CliFixture("strand_synth_needle_") {}
};

std::vector<io::Json> readJsonLines(const std::string& path) {
  std::ifstream in(path);
  std::vector<io::Json> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(io::Json::parse(line));
  return lines;
}

TEST_F(SynthNeedleCli, WritesFramesStreamCalibrationsAndTruthThatAgree) {
  const test::CliRun r =
      run("synth-needle --out " + path("o") + " --frames 30 --size 128x96 --fps 10 --seed 2");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("needle: 30 frames of 128x96 at 10 fps"), std::string::npos) << r.out;
  std::size_t pngs = 0;
  for (const auto& e : std::filesystem::directory_iterator(path("o/frames")))
    pngs += e.is_regular_file() ? 1 : 0;
  EXPECT_EQ(pngs, 30u);
  const cv::Mat img = cv::imread(path("o/frames/frame_000029_needle.png"), cv::IMREAD_UNCHANGED);
  EXPECT_EQ(img.size(), cv::Size(128, 96));
  EXPECT_EQ(img.type(), CV_8UC1);

  const nd::KinematicParams truth = nd::readKinematicParams(path("o/calibration_true.yml"));
  const nd::KinematicParams nominal = nd::readKinematicParams(path("o/calibration_nominal.yml"));
  EXPECT_NEAR(nominal.x_off - truth.x_off, 12.0 * 96 / 480, 1e-9);
  const std::vector<nd::FeedbackSample> stream = nd::readFeedbackCsv(path("o/kinematics.csv"));
  ASSERT_EQ(stream.size(), 301u);  // 2.9 s of frames + 0.1 s
  const std::vector<io::Json> lines = readJsonLines(path("o/truth.jsonl"));
  ASSERT_EQ(lines.size(), 30u);
  double worst = 0;
  for (const io::Json& j : lines) {
    // The stream interpolated at the frame time through the true map: within
    // the stream's noise of the truth tip.
    const double t = j.at("t").get<double>();
    const auto k = static_cast<std::size_t>(std::floor(t * 100 + 1e-9));
    ASSERT_LT(k + 1, stream.size());
    const double a = (t - stream[k].tCapture) / 0.01;
    nd::ActuatorFeedback f;
    f.length_mm = (1 - a) * stream[k].feedback.length_mm + a * stream[k + 1].feedback.length_mm;
    f.angle_deg = (1 - a) * stream[k].feedback.angle_deg + a * stream[k + 1].feedback.angle_deg;
    const Eigen::Vector2d tip(j.at("tip")[0].get<double>(), j.at("tip")[1].get<double>());
    worst = std::max(worst, (nd::forwardKinematics(truth, f) - tip).norm());
    // The truth's own feedback maps exactly onto its tip.
    nd::ActuatorFeedback exact{j.at("length_mm").get<double>(), j.at("angle_feedback_deg").get<double>()};
    EXPECT_LT((nd::forwardKinematics(truth, exact) - tip).norm(), 1e-6);
    const double visible = j.at("visible_fraction").get<double>();
    EXPECT_GE(visible, 0.0);
    EXPECT_LE(visible, 1.0);
  }
  EXPECT_LT(worst, 0.5);
  EXPECT_EQ(lines[29].at("frame"), 29);
  EXPECT_NEAR(lines[29].at("t").get<double>(), 2.9, 1e-12);
}

TEST_F(SynthNeedleCli, JsonAndVideo) {
  const test::CliRun r =
      run("synth-needle --json --quiet --video --out " + path("v") + " --frames 3 --size 128x96");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(r.err.empty()) << r.err;
  const io::Json j = io::Json::parse(r.out, nullptr, false);
  ASSERT_FALSE(j.is_discarded()) << r.out;
  EXPECT_EQ(j.at("frames"), 3);
  EXPECT_GT(std::filesystem::file_size(j.at("files").at("frames").get<std::string>()), 0u);
  EXPECT_FALSE(std::filesystem::exists(path("v/frames")));
  EXPECT_EQ(readJsonLines(j.at("files").at("truth").get<std::string>()).size(), 3u);
}

TEST_F(SynthNeedleCli, BadOptionsExitTwo) {
  const std::string out = " --out " + path("o");
  expectBadInput("synth-needle", "--out");
  expectBadInput("synth-needle --frames 0" + out, "--frames");
  expectBadInput("synth-needle --size 32x32" + out, "--size");
  expectBadInput("synth-needle --size 128" + out, "--size");
  expectBadInput("synth-needle --fps 0" + out, "--fps");
  expectBadInput("synth-needle --seed -1" + out, "--seed");
  EXPECT_FALSE(std::filesystem::exists(path("o/truth.jsonl")));
}

}  // namespace
}  // namespace strand::eval
