// `strand calibrate-needle` (tracking/needle/offline_calibration.hpp) on a
// small synth-needle sequence: the YAML it writes and the --json summary;
// exit code 2 with a one-line error for each bad input of issue 10 (a
// kinematics CSV with a missing column, unsorted times or NaN, a calibration
// YAML missing a field, frames of different sizes, a stream that does not
// overlap the frames, too few usable detections, no needle without a
// nominal calibration).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <string>

#include "strand/io/json.hpp"
#include "strand/tracking/needle/kinematics_io.hpp"
#include "support/cli_fixture.hpp"

namespace strand {
namespace {

namespace nd = tracking::needle;

class CalibrateNeedleCli : public test::CliFixture {
 protected:
  CalibrateNeedleCli() : CliFixture("strand_calibrate_needle_") {}
  std::string write(const std::string& name, const std::string& text) const {
    std::ofstream(path(name)) << text;
    return path(name);
  }
  // n blank 64x48 frames in dir/, plus one of `oddSize` when given.
  std::string blankFrames(const std::string& dir, int n, cv::Size oddSize = {}) const {
    std::filesystem::create_directories(path(dir));
    for (int i = 0; i < n; ++i)
      cv::imwrite(path(dir + "/f" + std::to_string(i) + ".png"), cv::Mat(48, 64, CV_8UC1, cv::Scalar(40)));
    if (!oddSize.empty())
      cv::imwrite(path(dir + "/f" + std::to_string(n) + ".png"), cv::Mat(oddSize, CV_8UC1, cv::Scalar(40)));
    return path(dir);
  }
  // Feedback 0..1 s at 10 Hz, shifted by `t0` s.
  std::string kinematics(const std::string& name, double t0 = 0.0) const {
    std::string text = "t_capture,t_arrival,length_mm,angle_deg\n";
    for (int i = 0; i <= 10; ++i) {
      const double t = t0 + 0.1 * i;
      text += std::to_string(t) + "," + std::to_string(t + 0.004) + "," + std::to_string(20 + i) + ",30\n";
    }
    return write(name, text);
  }
  std::string args(const std::string& frames, const std::string& kin, const std::string& extra = "") const {
    return "calibrate-needle --frames " + frames + " --kinematics " + kin + " --out " + path("out.yml") +
           " --fps 10 --quiet " + extra;
  }
};

TEST_F(CalibrateNeedleCli, CalibratesASynthNeedleSequenceAndWritesTheYaml) {
  ASSERT_EQ(
      run("synth-needle --quiet --out " + path("s") + " --frames 40 --size 400x300 --fps 10 --seed 4").code,
      0);
  const test::CliRun r =
      run("calibrate-needle --frames " + path("s/frames") + " --kinematics " + path("s/kinematics.csv") +
          " --calibration " + path("s/calibration_nominal.yml") + " --fps 10 --out " + path("kin.yml") +
          " --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const io::Json j = io::Json::parse(r.out);
  EXPECT_EQ(j.at("frames"), 40);
  EXPECT_EQ(j.at("frames_with_kinematics"), 40);
  EXPECT_EQ(j.at("detector"), "hough");
  EXPECT_EQ(j.at("start"), "nominal");
  EXPECT_GE(j.at("used").get<int>(), 20);
  EXPECT_EQ(j.at("inliers").get<int>() + j.at("outliers").get<int>(), j.at("used").get<int>());
  EXPECT_LT(j.at("residual_px").at("rms_inlier").get<double>(),
            j.at("initial_residual_px").at("rms").get<double>());
  const nd::KinematicParams fitted = nd::readKinematicParams(path("kin.yml"));
  EXPECT_DOUBLE_EQ(fitted.x_off, j.at("params").at("x_off").get<double>());
  EXPECT_EQ(j.at("fitted"), io::Json::array({"theta_off", "x_off", "y_off"}));
  const test::CliRun text = run("calibrate-needle --quiet --frames " + path("s/frames") + " --kinematics " +
                                path("s/kinematics.csv") + " --calibration " +
                                path("s/calibration_nominal.yml") + " --fps 10 --out " + path("again.yml"));
  ASSERT_EQ(text.code, 0) << text.err;
  EXPECT_NE(text.out.find("frames: 40 read, 40 with kinematics"), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("start from the nominal calibration"), std::string::npos) << text.out;
  EXPECT_EQ(nd::readKinematicParams(path("again.yml")).x_off, fitted.x_off);
  // Without a nominal calibration: the insertion search's tips.
  const test::CliRun automatic =
      run("calibrate-needle --frames " + path("s/frames") + " --kinematics " + path("s/kinematics.csv") +
          " --fps 10 --out " + path("auto.yml") + " --json");
  ASSERT_EQ(automatic.code, 0) << automatic.err;
  const io::Json a = io::Json::parse(automatic.out);
  EXPECT_EQ(a.at("start"), "detections");
  EXPECT_EQ(a.at("detector"), "search");
  EXPECT_GE(a.at("used").get<int>(), 20);
  EXPECT_TRUE(std::filesystem::exists(path("auto.yml")));
}

TEST_F(CalibrateNeedleCli, BadKinematicsCsvIsExitTwoWithOneLine) {
  const std::string frames = blankFrames("f", 10);
  expectBadInput(args(frames, write("cols.csv", "t_capture,length_mm,angle_deg\n0,20,30\n")), "t_arrival");
  expectBadInput(args(frames, write("order.csv",
                                    "t_capture,t_arrival,length_mm,angle_deg\n0,0.01,20,30\n0.2,0.21,21,30\n"
                                    "0.1,0.11,22,30\n")),
                 "not increasing");
  expectBadInput(args(frames, write("nan.csv", "t_capture,t_arrival,length_mm,angle_deg\n0,0.01,nan,30\n")),
                 "not finite");
  expectBadInput(args(frames, kinematics("late.csv", 100.0)), "does not overlap");
  EXPECT_FALSE(std::filesystem::exists(path("out.yml")));
}

TEST_F(CalibrateNeedleCli, BadCalibrationFramesAndOptionsAreExitTwoWithOneLine) {
  const std::string frames = blankFrames("f", 10);
  const std::string kin = kinematics("kin.csv");
  const std::string yaml = write("cal.yml",
                                 "%YAML:1.0\n---\np_l: 4.0\nl_off: 60.0\np_theta: 1.0\ntheta_off: 5.0\n"
                                 "x_scale: 1.0\ny_scale: 1.0\nx_off: 40.0\n");
  expectBadInput(args(frames, kin, "--calibration " + yaml), "'y_off': missing");
  expectBadInput(args(blankFrames("odd", 3, cv::Size(32, 48)), kin), "size");
  expectBadInput(args(frames, kin), "too few usable detections");
  expectBadInput(args(frames, kin), "no needle found");
  expectBadInput(args(frames, kin, "--detector frangi"), "--detector");
  expectBadInput("calibrate-needle --quiet --frames " + frames + " --kinematics " + kin + " --out " +
                     path("out.yml") + " --timestamps " + write("ts.csv", "t\n0\n0.1\n"),
                 "2 times for 10 frames");
  expectBadInput(args(frames, kin, "--timestamps " + path("ts.csv")), "not both");
  expectBadInput(args(frames, kin, "--min-detections 3"), "--min-detections");
  expectBadInput("calibrate-needle --frames " + frames + " --out " + path("out.yml"), "--kinematics");
  EXPECT_FALSE(std::filesystem::exists(path("out.yml")));
}

}  // namespace
}  // namespace strand
