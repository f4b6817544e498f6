// Issue 13's defects, one test each (docs/reliability.md): a deeply nested
// camera file, non-regular files as inputs, writes to a full disk, a
// truncated JPEG and an output that is also an input. Each failed before its
// fix: a crash (exit 139), a hang (ended here by `timeout`, exit 124), exit 0
// or exit 1.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <string>

#include "strand/error.hpp"
#include "strand/geometry/rig_io.hpp"
#include "strand/io/checked_file.hpp"
#include "strand/io/flo_io.hpp"
#include "strand/io/image_io.hpp"
#include "support/cli_fixture.hpp"
#include "support/test_support.hpp"

using namespace strand;
namespace fs = std::filesystem;

namespace {

class Reliability : public test::CliFixture {
 protected:
  Reliability() : CliFixture("strand_reliability_") {}
  void SetUp() override {
    CliFixture::SetUp();
    writeTwoNoisePngs();
  }
  void expectBoundedBadInput(const std::string& args, const std::string& mention) const {
    const test::CliRun r = runBounded(args);
    EXPECT_EQ(r.code, 2) << args << "\n" << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << "one-line error: " << r.err;
    EXPECT_NE(r.err.find(mention), std::string::npos) << "should mention '" << mention << "': " << r.err;
  }
  void write(const std::string& name, const std::string& text) const {
    std::ofstream(path(name), std::ios::binary) << text;
  }
  std::string read(const std::string& name) const {
    std::ifstream in(path(name), std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  }
  std::string calibrateMirror(const std::string& camera) const {
    return "calibrate-mirror --image a.png --camera " + camera + " --grid 8x6 --spacing 30 --out m.yml";
  }
};

geometry::Intrinsics someCamera() {
  geometry::Intrinsics c;
  c.K << 100, 0, 64, 0, 100, 48, 0, 0, 1;
  c.width = 128;
  c.height = 96;
  return c;
}

}  // namespace

TEST_F(Reliability, DeeplyNestedCameraFilesAreRefusedNotACrash) {
  const int n = 50000;
  write("n.yml", "%YAML:1.0\n---\na: " + std::string(n, '[') + std::string(n, ']') + "\n");
  write("n.json", "{\"a\": " + std::string(n, '[') + std::string(n, ']') + "}\n");
  std::string xml = "<?xml version=\"1.0\"?>\n<opencv_storage>";
  for (int i = 0; i < n; ++i) xml += "<a>";
  for (int i = 0; i < n; ++i) xml += "</a>";
  write("n.xml", xml + "</opencv_storage>\n");
  for (const char* f : {"n.yml", "n.json", "n.xml"}) {
    SCOPED_TRACE(f);
    expectBoundedBadInput(calibrateMirror(f), std::string(f) + ": nesting is");
  }
}

TEST_F(Reliability, NestingDepthCountsFlowBlockAndXmlLevels) {
  EXPECT_EQ(io::nestingDepth("a: 1\n"), 0);
  EXPECT_EQ(io::nestingDepth("a: [[1, 2], [3]]\n"), 2);
  EXPECT_EQ(io::nestingDepth("a: \"[[[[\" # {{{{\n"), 0);  // quoted and commented brackets
  EXPECT_EQ(io::nestingDepth("<r><a><b/></a></r>"), 2);
  EXPECT_GE(io::nestingDepth("a:\n" + std::string(300, ' ') + "b: 1\n"), 100);
}

TEST_F(Reliability, CameraFilesRoundTripInEveryFormatThroughTheCheckedOpener) {
  for (const char* f : {"c.yml", "c.xml", "c.json"}) {
    SCOPED_TRACE(f);
    geometry::writeCamera(path(f), someCamera());
    EXPECT_EQ(geometry::readCamera(path(f)).K, someCamera().K);
  }
}

TEST_F(Reliability, CameraFileThatIsNotARegularFileIsExit2) {
  fs::create_directories(path("dir.yml"));
  ASSERT_EQ(::mkfifo(path("fifo.yml").c_str(), 0600), 0);
  expectBoundedBadInput(calibrateMirror("dir.yml"), "is a directory");
  expectBoundedBadInput(calibrateMirror("/dev/null"), "not a regular file");
  expectBoundedBadInput(calibrateMirror("/dev/zero"), "not a regular file");
  expectBoundedBadInput(calibrateMirror("fifo.yml"), "not a regular file");
}

TEST_F(Reliability, OversizedCameraFileIsRefused) {
  write("big.yml", "%YAML:1.0\n---\nK: 1\n" + std::string(io::kMaxTextFileBytes, '#'));
  expectBoundedBadInput(calibrateMirror("big.yml"), "limit for calibration files");
}

TEST_F(Reliability, FifoAsImageInputIsRefusedNotAHang) {
  ASSERT_EQ(::mkfifo(path("fifo.png").c_str(), 0600), 0);
  expectBoundedBadInput("frangi fifo.png out.tif --backend cpu", "not a regular file");
  expectBoundedBadInput("flow fifo.png a.png out.flo --backend cpu", "not a regular file");
}

TEST_F(Reliability, WritesToAFullDiskAreIoErrors) {
  if (!fs::exists("/dev/full")) GTEST_SKIP() << "no /dev/full";
  fs::create_symlink("/dev/full", path("full.png"));
  fs::create_symlink("/dev/full", path("full.tif"));
  fs::create_symlink("/dev/full", path("full.flo"));
  expectBoundedBadInput("motion-segment a.png b.png full.png --backend cpu", "full.png");
  expectBoundedBadInput("flow a.png b.png o.flo --visualize full.png --backend cpu", "full.png");
  expectBoundedBadInput("flow a.png b.png full.flo --backend cpu", "full.flo");
  expectBoundedBadInput("frangi a.png full.tif --backend cpu", "full.tif");
}

TEST_F(Reliability, CalibrationWritesToAFullDiskAreIoErrors) {
  if (!fs::exists("/dev/full")) GTEST_SKIP() << "no /dev/full";
  fs::create_symlink("/dev/full", path("full.yml"));
  const std::string what =
      test::errorOf([&] { geometry::writeCamera(path("full.yml"), someCamera()); }, ErrorCode::Io);
  EXPECT_NE(what.find("full.yml"), std::string::npos) << what;
  geometry::StereoRig rig;
  rig.left = rig.right = someCamera();
  test::errorOf([&] { geometry::writeRig(path("full.yml"), rig); }, ErrorCode::Io);
}

TEST_F(Reliability, TruncatedJpegIsExit2) {
  cv::Mat img(96, 128, CV_8U);
  cv::randu(img, 0, 255);
  ASSERT_TRUE(cv::imwrite(path("whole.jpg"), img));
  const std::string bytes = read("whole.jpg");
  write("cut.jpg", bytes.substr(0, bytes.size() / 2));
  EXPECT_EQ(io::readGrey(path("whole.jpg")).width(), 128);
  expectBoundedBadInput("frangi cut.jpg out.tif --backend cpu", "truncated JPEG");
}

TEST_F(Reliability, OutputThatIsAnInputOrAnotherOutputIsRefusedBeforeAnyWork) {
  io::writeFloatTiff(path("s.tif"), io::readGrey(path("a.png")));
  const std::string before = read("s.tif");
  expectBoundedBadInput("frangi s.tif s.tif --backend cpu", "refusing to overwrite an input");
  EXPECT_TRUE(read("s.tif") == before) << "s.tif was changed";
  expectBoundedBadInput("frangi s.tif ./sub/../s.tif --backend cpu", "refusing to overwrite an input");
  expectBoundedBadInput("frangi a.png o.tif --direction o.tif --backend cpu", "one file cannot hold both");
  EXPECT_FALSE(fs::exists(path("o.tif")));
  expectBoundedBadInput("flow a.png b.png b.png --backend cpu", "refusing to overwrite an input");
  expectBoundedBadInput("motion-segment a.png b.png a.png --backend cpu", "refusing to overwrite an input");
  fs::create_symlink(path("a.png"), path("link.png"));
  expectBoundedBadInput("flow a.png b.png o.flo --visualize link.png --backend cpu",
                        "refusing to overwrite an input");
}

TEST_F(Reliability, DemoReportOnAFullDiskIsAnIoError) {
  if (!fs::exists("/dev/full")) GTEST_SKIP() << "no /dev/full";
  fs::create_directories(path("demo"));
  fs::create_symlink("/dev/full", path("demo/report.json"));
  const test::CliRun r = runBounded("demo --out demo --size 128x96 --frames 2 --flow-pairs 1 --warmup 1");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("report.json: write failed"), std::string::npos) << r.err;
}
