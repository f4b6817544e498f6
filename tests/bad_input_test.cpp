// Bad input at the engine level: every case gets a strand::Error with a
// message that names the problem, never a crash or a silent result.
#include <gtest/gtest.h>

#include <limits>
#include <opencv2/core.hpp>

#include "cpu/cpu_backend.hpp"
#include "strand/device.hpp"
#include "strand/error.hpp"
#include "strand/io/convert.hpp"
#include "strand/segmentation.hpp"
#include "support/test_support.hpp"

using namespace strand;

using strand::test::errorOf;

namespace {

bool contains(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

}  // namespace

TEST(BadInput, EmptyImage) {
  auto be = cpu::create();
  EXPECT_TRUE(
      contains(errorOf([&] { segment(*be, Image(), FrangiParams{}); }, ErrorCode::InvalidImage), "empty"));
  EXPECT_TRUE(contains(errorOf([&] { io::toGrey(cv::Mat()); }, ErrorCode::InvalidImage), "empty"));
}

TEST(BadInput, NonPositiveSigma) {
  auto be = cpu::create();
  FrangiParams p;
  p.sigmas = {0.0f};
  EXPECT_TRUE(
      contains(errorOf([&] { segment(*be, Image(64, 48, 1), p); }, ErrorCode::InvalidArgument), "sigma"));
  p.sigmas = {-2.0f};
  EXPECT_TRUE(
      contains(errorOf([&] { segment(*be, Image(64, 48, 1), p); }, ErrorCode::InvalidArgument), "sigma"));
}

TEST(BadInput, SigmaWhoseKernelExceedsTheImage) {
  auto be = cpu::create();
  FrangiParams p;
  p.sigmas = {8.0f};  // 65-pixel kernel
  EXPECT_TRUE(contains(errorOf([&] { segment(*be, Image(64, 48, 1), p); }, ErrorCode::InvalidArgument),
                       "larger than"));
}

TEST(BadInput, NonFinitePixels) {
  auto be = cpu::create();
  Image img(64, 48, 1, 0.5f);
  img.at(10, 20) = std::numeric_limits<float>::infinity();
  EXPECT_TRUE(
      contains(errorOf([&] { segment(*be, img, FrangiParams{}); }, ErrorCode::InvalidImage), "non-finite"));
  cv::Mat m(48, 64, CV_32F, cv::Scalar(0.5));
  m.at<float>(5, 6) = std::numeric_limits<float>::quiet_NaN();
  EXPECT_TRUE(contains(errorOf([&] { io::toGrey(m); }, ErrorCode::InvalidImage), "non-finite"));
}

TEST(BadInput, UnsupportedPixelType) {
  EXPECT_TRUE(
      contains(errorOf([&] { io::toGrey(cv::Mat(8, 8, CV_64F, cv::Scalar(0))); }, ErrorCode::InvalidImage),
               "unsupported pixel type"));
  EXPECT_TRUE(
      contains(errorOf([&] { io::toGrey(cv::Mat(8, 8, CV_8SC1, cv::Scalar(0))); }, ErrorCode::InvalidImage),
               "unsupported pixel type"));
  EXPECT_TRUE(
      contains(errorOf([&] { io::toGrey(cv::Mat(8, 8, CV_8UC2, cv::Scalar(0))); }, ErrorCode::InvalidImage),
               "channel"));
}

TEST(BadInput, MissingBackendOrDevice) {
  DeviceRequest r;
  r.backend = "metal";
  EXPECT_TRUE(contains(errorOf([&] { createBackend(r); }, ErrorCode::InvalidArgument), "unknown backend"));
  r.backend = "cpu";
  r.device = "no-such-device-xyz";
  const std::string msg = errorOf([&] { createBackend(r); }, ErrorCode::BackendUnavailable);
  EXPECT_TRUE(contains(msg, "no-such-device-xyz"));
  EXPECT_TRUE(contains(msg, "found")) << "the error lists what was found";
  // Falling back happens only when asked for.
  r.allowFallback = true;
  auto be = createBackend(r);
  ASSERT_TRUE(be);
  EXPECT_EQ(be->kind(), BackendKind::Cpu);
  for (const char* gpu : {"vulkan", "opencl"}) {
    DeviceRequest g;
    g.backend = gpu;
    g.device = "no-such-device-xyz";
    errorOf([&] { createBackend(g); }, ErrorCode::BackendUnavailable);
  }
}

TEST(Convert, IntegerTypesMapToUnitRange) {
  cv::Mat u8(2, 2, CV_8UC1, cv::Scalar(255));
  EXPECT_FLOAT_EQ(io::toGrey(u8).at(0, 0), 1.0f);
  cv::Mat u16(2, 2, CV_16UC1, cv::Scalar(65535 / 5));
  EXPECT_NEAR(io::toGrey(u16).at(1, 1), 0.2f, 1e-4f);
  cv::Mat bgr(2, 2, CV_8UC3, cv::Scalar(0, 0, 255));  // pure red
  EXPECT_NEAR(io::toGrey(bgr).at(0, 0), 0.299f, 1e-3f);
  io::GreyOptions pick;
  pick.channel = 2;
  EXPECT_FLOAT_EQ(io::toGrey(bgr, pick).at(0, 0), 1.0f);
  pick.channel = 3;
  EXPECT_THROW(io::toGrey(bgr, pick), Error);
}
