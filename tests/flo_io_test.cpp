// Middlebury .flo reading and writing: round trips, the unknown-flow
// marker, and clear Io errors for corrupt and truncated files; the colour
// wheel's orientation.
#include <gtest/gtest.h>

#include <unistd.h>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "strand/error.hpp"
#include "strand/io/flo_io.hpp"
#include "strand/io/flow_visualize.hpp"

using namespace strand;
namespace fs = std::filesystem;

namespace {

class FloIo : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("strand_flo_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  void writeBytes(const std::string& name, const std::vector<unsigned char>& bytes) const {
    std::ofstream out(path(name), std::ios::binary);
    out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  }
  std::vector<unsigned char> readBytes(const std::string& name) const {
    std::ifstream in(path(name), std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  }
  void expectIo(const std::string& name, const std::string& mention) const {
    try {
      (void)io::readFlo(path(name));
      ADD_FAILURE() << name << ": no error";
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), ErrorCode::Io) << e.what();
      EXPECT_NE(std::string(e.what()).find(mention), std::string::npos) << e.what();
    }
  }
  fs::path dir_;
};

Image field(int w, int h) {
  Image f(w, h, 2);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      f.at(x, y, 0) = 0.25f * x - 3.0f;
      f.at(x, y, 1) = -0.5f * y + 0.125f;
    }
  return f;
}

}  // namespace

TEST_F(FloIo, RoundTripIsExact) {
  const Image f = field(13, 7);
  io::writeFlo(path("a.flo"), f);
  const auto bytes = readBytes("a.flo");
  ASSERT_EQ(bytes.size(), 12u + 13 * 7 * 8);
  float tag;
  std::memcpy(&tag, bytes.data(), 4);  // little-endian host (x86, ARM)
  EXPECT_EQ(tag, 202021.25f);
  const Image g = io::readFlo(path("a.flo"));
  ASSERT_EQ(g.width(), 13);
  ASSERT_EQ(g.height(), 7);
  ASSERT_EQ(g.channels(), 2);
  EXPECT_EQ(std::memcmp(f.data(), g.data(), f.bytes()), 0);
}

// A fixture spelled out byte for byte: "PIEH", width 3, height 2 (int32,
// little-endian; width first), then (u, v) per pixel, rows top to bottom.
// A reader and a writer that both swapped width and height would pass the
// round trip; neither passes this.
std::vector<unsigned char> threeByTwoFixture() {
  std::vector<unsigned char> b{'P', 'I', 'E', 'H', 3, 0, 0, 0, 2, 0, 0, 0};
  for (int y = 0; y < 2; ++y)
    for (int x = 0; x < 3; ++x)
      for (const float v : {static_cast<float>(x + 10 * y), -0.5f * static_cast<float>(y)}) {
        unsigned char f[4];
        std::memcpy(f, &v, 4);  // little-endian host (x86, ARM)
        b.insert(b.end(), f, f + 4);
      }
  return b;
}

TEST_F(FloIo, ReadsAFixtureWithKnownHeaderBytes) {
  writeBytes("fixture.flo", threeByTwoFixture());
  const Image g = io::readFlo(path("fixture.flo"));
  ASSERT_EQ(g.width(), 3);
  ASSERT_EQ(g.height(), 2);
  ASSERT_EQ(g.channels(), 2);
  for (int y = 0; y < 2; ++y)
    for (int x = 0; x < 3; ++x) {
      EXPECT_EQ(g.at(x, y, 0), static_cast<float>(x + 10 * y)) << x << "," << y;
      EXPECT_EQ(g.at(x, y, 1), -0.5f * static_cast<float>(y)) << x << "," << y;
    }
}

TEST_F(FloIo, WritesTheFixtureByteForByte) {
  Image f(3, 2, 2);
  for (int y = 0; y < 2; ++y)
    for (int x = 0; x < 3; ++x) {
      f.at(x, y, 0) = static_cast<float>(x + 10 * y);
      f.at(x, y, 1) = -0.5f * static_cast<float>(y);
    }
  io::writeFlo(path("w.flo"), f);
  EXPECT_EQ(readBytes("w.flo"), threeByTwoFixture());
}

TEST_F(FloIo, UnknownFlowMarkerIsKept) {
  Image f = field(4, 3);
  f.at(1, 1, 0) = 1e10f;
  io::writeFlo(path("u.flo"), f);
  const Image g = io::readFlo(path("u.flo"));
  EXPECT_FALSE(io::isKnownFlow(g.at(1, 1, 0), g.at(1, 1, 1)));
  EXPECT_TRUE(io::isKnownFlow(g.at(0, 0, 0), g.at(0, 0, 1)));
  EXPECT_FALSE(io::isKnownFlow(std::nanf(""), 0.0f));
}

TEST_F(FloIo, CorruptFiles) {
  expectIo("missing.flo", "no such file");
  writeBytes("short.flo", {0x66, 0x66});
  expectIo("short.flo", "shorter than the 12-byte header");
  // A PNG signature where the tag should be.
  writeBytes("png.flo", {0x89, 'P', 'N', 'G', 0x0d, 0x0a, 0x1a, 0x0a, 0, 0, 0, 13});
  expectIo("png.flo", "tag is not 202021.25");
  io::writeFlo(path("good.flo"), field(5, 4));
  auto bytes = readBytes("good.flo");
  auto negative = bytes;
  negative[4] = 0xff, negative[5] = 0xff, negative[6] = 0xff, negative[7] = 0xff;  // width -1
  writeBytes("negative.flo", negative);
  expectIo("negative.flo", "corrupt .flo header: size -1x4");
  auto huge = bytes;
  huge[8] = 0xff, huge[9] = 0xff, huge[10] = 0xff, huge[11] = 0x7f;  // height 2^31-1
  writeBytes("huge.flo", huge);
  expectIo("huge.flo", "corrupt .flo header");
  auto extra = bytes;
  extra.push_back(0);
  writeBytes("extra.flo", extra);
  expectIo("extra.flo", "1 bytes after the 5x4 field");
  fs::create_directories(path("dir.flo"));
  expectIo("dir.flo", "not a regular file");
}

TEST_F(FloIo, TruncatedFile) {
  io::writeFlo(path("good.flo"), field(5, 4));
  auto bytes = readBytes("good.flo");
  bytes.resize(bytes.size() - 3);
  writeBytes("cut.flo", bytes);
  expectIo("cut.flo", "truncated .flo file: a 5x4 field needs 172 bytes, the file has 169");
  bytes.resize(12);
  writeBytes("header.flo", bytes);
  expectIo("header.flo", "truncated");
}

TEST_F(FloIo, WriteErrors) {
  try {
    io::writeFlo(path("x.flo"), Image(4, 4, 1));
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::InvalidImage);
  }
  try {
    io::writeFlo(path("no/such/dir/x.flo"), field(2, 2));
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::Io);
  }
}

TEST(FlowColourWheel, DirectionsAndMagnitude) {
  // The wheel runs red -> yellow -> green -> cyan -> blue -> magenta.
  Image f(5, 1, 2);
  f.at(0, 0, 0) = 1;   // right
  f.at(1, 0, 0) = -1;  // left
  f.at(2, 0, 1) = 1;   // down
  f.at(3, 0, 1) = -1;  // up
  // pixel 4: zero flow -> white
  const cv::Mat pic = io::flowColourWheel(f, 1.0f);
  ASSERT_EQ(pic.type(), CV_8UC3);
  const auto bgr = [&](int x) { return pic.at<cv::Vec3b>(0, x); };
  EXPECT_EQ(bgr(4), cv::Vec3b(255, 255, 255));
  // Right is red (Middlebury's colorcode.cpp: angle atan2(-v, -u) starts
  // the wheel there); left, half way round, is cyan-green.
  EXPECT_GT(bgr(0)[2], 200);
  EXPECT_LT(bgr(0)[0], 60);
  EXPECT_LT(bgr(1)[2], 60);
  EXPECT_GT(bgr(1)[1], 150);
  // Up and down differ.
  EXPECT_NE(bgr(2), bgr(3));
  // Unknown flow is black.
  Image u(1, 1, 2);
  u.at(0, 0, 0) = 1e10f;
  EXPECT_EQ(io::flowColourWheel(u).at<cv::Vec3b>(0, 0), cv::Vec3b(0, 0, 0));
}
