// The caller-frame view: validation, scaling, luma, stride, and the
// pipeline's submit(ImageView) against submit(Image) of the same frame.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "strand/backend.hpp"
#include "strand/error.hpp"
#include "strand/image_view.hpp"
#include "strand/pipeline.hpp"
#include "strand/stages.hpp"
#include "support/test_support.hpp"

namespace strand {
namespace {

TEST(ImageView, EightBitGreyWithPaddedStrideIsScaledToUnitRange) {
  const int w = 5, h = 3, stride = 8;
  std::vector<std::uint8_t> buf(static_cast<std::size_t>(stride) * h,
                                77);  // padding must not be read as pixels
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) buf[y * stride + x] = static_cast<std::uint8_t>(10 * y + x);
  ImageView v{buf.data(), w, h, PixelType::U8, PixelLayout::Grey, stride};
  const Image img = toGreyImage(v);
  ASSERT_EQ(img.width(), w);
  ASSERT_EQ(img.height(), h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) EXPECT_FLOAT_EQ(img.at(x, y), (10 * y + x) / 255.0f);
}

TEST(ImageView, SixteenBitBgrxIsLumaOfTheRightChannels) {
  // One pixel: B = 0, G = 0, R = 65535 -> 0.299; x (4th) ignored.
  std::vector<std::uint16_t> px{0, 0, 65535, 1234, 65535, 0, 0, 999};
  ImageView bgrx{px.data(), 2, 1, PixelType::U16, PixelLayout::BGRA, 0};
  Image img = toGreyImage(bgrx);
  EXPECT_NEAR(img.at(0, 0), 0.299f, 1e-6);
  EXPECT_NEAR(img.at(1, 0), 0.114f, 1e-6);
  ImageView rgbx = bgrx;
  rgbx.layout = PixelLayout::RGBA;
  img = toGreyImage(rgbx);
  EXPECT_NEAR(img.at(0, 0), 0.114f, 1e-6);
  EXPECT_NEAR(img.at(1, 0), 0.299f, 1e-6);
}

TEST(ImageView, BadViewsAreRejectedWithTheReason) {
  std::vector<float> f(12, 0.5f);
  ImageView ok{f.data(), 4, 3, PixelType::F32, PixelLayout::Grey, 0};
  EXPECT_NO_THROW(validateImageView(ok, "t"));
  ImageView null = ok;
  null.data = nullptr;
  EXPECT_NE(test::errorOf([&] { validateImageView(null, "t"); }, ErrorCode::InvalidImage).find("null"),
            std::string::npos);
  ImageView shortStride = ok;
  shortStride.strideBytes = 12;
  EXPECT_NE(test::errorOf([&] { validateImageView(shortStride, "t"); }, ErrorCode::InvalidImage)
                .find("shorter than a row"),
            std::string::npos);
  ImageView oddStride = ok;
  oddStride.strideBytes = 17;
  EXPECT_NE(
      test::errorOf([&] { validateImageView(oddStride, "t"); }, ErrorCode::InvalidImage).find("multiple"),
      std::string::npos);
  ImageView badType = ok;
  badType.type = static_cast<PixelType>(7);
  EXPECT_NE(
      test::errorOf([&] { validateImageView(badType, "t"); }, ErrorCode::InvalidArgument).find("pixel type"),
      std::string::npos);
  f[5] = std::numeric_limits<float>::quiet_NaN();
  EXPECT_NE(test::errorOf([&] { toGreyImage(ok); }, ErrorCode::InvalidImage).find("pixel (1, 1)"),
            std::string::npos);
}

TEST(ImageView, PipelineSubmitOfAViewMatchesSubmitOfTheConvertedImage) {
  std::string why;
  auto backend = test::makeBackend(BackendKind::Cpu, &why);
  ASSERT_NE(backend, nullptr) << why;
  const int w = 32, h = 24;
  std::vector<std::uint8_t> bgr(static_cast<std::size_t>(w) * h * 3);
  for (std::size_t i = 0; i < bgr.size(); ++i) bgr[i] = static_cast<std::uint8_t>((i * 37) % 251);
  ImageView v{bgr.data(), w, h, PixelType::U8, PixelLayout::BGR, 0};
  auto run = [&](auto&& submitOne) {
    PipelineOptions opt;
    opt.readback = {"vesselness"};
    Pipeline p(*backend, w, h, opt);
    FrangiParams fp;
    p.add(makeFrangiStage(fp));
    return p.wait(submitOne(p)).outputs.at("vesselness");
  };
  const Image a = run([&](Pipeline& p) { return p.submit(v); });
  const Image b = run([&](Pipeline& p) { return p.submit(toGreyImage(v)); });
  ASSERT_EQ(a.pixelCount(), b.pixelCount());
  for (std::size_t i = 0; i < a.pixelCount(); ++i) ASSERT_EQ(a.data()[i], b.data()[i]);
}

}  // namespace
}  // namespace strand
