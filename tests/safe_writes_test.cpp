// Safe writes, distinct outputs, the pixel cap and the float TIFF bounds
// (docs/reliability.md, issue 13 items 3 and 5): a write that fails leaves
// the old file byte for byte and no temporary; concurrent writers give one
// whole file; a second output that fails leaves the first output's old file;
// an output that is an input is refused before any work; a small file that
// declares a huge image is refused from its header.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <thread>
#include <vector>

#include "strand/error.hpp"
#include "strand/io/atomic_file.hpp"
#include "strand/io/checked_file.hpp"
#include "strand/io/float_tiff.hpp"
#include "strand/io/image_header.hpp"
#include "strand/io/image_io.hpp"
#include "strand/io/picture_sink.hpp"
#include "support/cli_fixture.hpp"
#include "support/test_support.hpp"

using namespace strand;
namespace fs = std::filesystem;

namespace {

class SafeWrites : public test::CliFixture {
 protected:
  SafeWrites() : CliFixture("strand_safe_writes_") {}
  void SetUp() override {
    CliFixture::SetUp();
    writeTwoNoisePngs();
  }
  void TearDown() override {
    io::setMaxImagePixels(io::kDefaultMaxImagePixels);
    CliFixture::TearDown();
  }
  void write(const std::string& name, const std::string& bytes) const {
    std::ofstream(path(name), std::ios::binary) << bytes;
  }
  std::string read(const std::string& name) const {
    std::ifstream in(path(name), std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  }
  // The names in the test folder, hidden temporaries included.
  std::vector<std::string> names(const std::string& sub = "") const {
    std::vector<std::string> out;
    for (const auto& e : fs::directory_iterator(dir_ / sub)) out.push_back(e.path().filename().string());
    std::sort(out.begin(), out.end());
    return out;
  }
  std::size_t hiddenFiles() const {
    std::size_t n = 0;
    for (const std::string& name : names()) n += name[0] == '.' ? 1 : 0;
    return n;
  }
  // A command that must be refused with exit 2 and one line naming `mention`.
  void expectRefusedAny(const std::string& args, const std::string& mention) const {
    const test::CliRun r = runBounded(args);
    EXPECT_EQ(r.code, 2) << args << "\n" << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << "one-line error: " << r.err;
    EXPECT_EQ(r.err.rfind("strand: error: ", 0), 0u) << r.err;
    EXPECT_NE(r.err.find(mention), std::string::npos)
        << args << ": should mention '" << mention << "': " << r.err;
  }
  void expectRefused(const std::string& args, const std::string& mention) const {
    expectRefusedAny(args + " --backend cpu", mention);
  }
};

// The CRC-32 of PNG chunks (ISO 3309), bit by bit: small inputs only.
std::uint32_t crc32(const std::string& bytes) {
  std::uint32_t c = 0xFFFFFFFFu;
  for (unsigned char b : bytes) {
    c ^= b;
    for (int k = 0; k < 8; ++k) c = (c >> 1) ^ (0xEDB88320u & (0u - (c & 1u)));
  }
  return c ^ 0xFFFFFFFFu;
}

std::string be32(std::uint32_t v) {
  return {static_cast<char>(v >> 24), static_cast<char>(v >> 16), static_cast<char>(v >> 8),
          static_cast<char>(v)};
}

std::string pngChunk(const std::string& type, const std::string& data) {
  return be32(static_cast<std::uint32_t>(data.size())) + type + data + be32(crc32(type + data));
}

// A valid PNG signature and IHDR declaring width x height 8-bit grey, then a
// tiny (wrong) IDAT and IEND: about 60 bytes.
std::string pngDeclaring(std::uint32_t width, std::uint32_t height) {
  const std::string ihdr = be32(width) + be32(height) + std::string("\x08\x00\x00\x00\x00", 5);
  const std::string idat("\x78\x9c\x63\x00\x00\x00\x01\x00\x01", 9);
  return std::string("\x89PNG\r\n\x1a\n", 8) + pngChunk("IHDR", ihdr) + pngChunk("IDAT", idat) +
         pngChunk("IEND", "");
}

std::string le16(std::uint16_t v) {
  return {static_cast<char>(v), static_cast<char>(v >> 8)};
}
std::string le32(std::uint32_t v) {
  return le16(static_cast<std::uint16_t>(v)) + le16(static_cast<std::uint16_t>(v >> 16));
}

// A little-endian, uncompressed, one-strip float TIFF whose tags declare
// width x height x spp floats while the file holds only `dataBytes` of them.
std::string tiffDeclaring(std::uint32_t width, std::uint32_t height, std::uint16_t spp,
                          std::uint32_t dataBytes) {
  struct Tag {
    std::uint16_t id, type;
    std::uint32_t value;
  };
  const std::uint32_t dataOffset = 8;
  const std::vector<Tag> tags = {{256, 4, width}, {257, 4, height}, {258, 3, 32},
                                 {259, 3, 1},     {262, 3, 1},      {273, 4, dataOffset},
                                 {277, 3, spp},   {278, 4, height}, {279, 4, width * height * spp * 4u},
                                 {284, 3, 1},     {339, 3, 3}};
  std::string out = "II" + le16(42) + le32(dataOffset + dataBytes) + std::string(dataBytes, '\0');
  out += le16(static_cast<std::uint16_t>(tags.size()));
  for (const Tag& t : tags) {
    out += le16(t.id) + le16(t.type) + le32(1);
    out += t.type == 3 ? le16(static_cast<std::uint16_t>(t.value)) + le16(0) : le32(t.value);
  }
  return out + le32(0);
}

Image smallImage(float value) {
  Image im(128, 96, 1);
  for (int y = 0; y < im.height(); ++y)
    for (int x = 0; x < im.width(); ++x) im.at(x, y, 0) = value + static_cast<float>(x + y) / 1000.0f;
  return im;
}

}  // namespace

// --- safe writes ---

TEST_F(SafeWrites, AWriterThatThrowsMidwayLeavesTheOldFileAndNoTemporary) {
  write("out.bin", "the old contents");
  const std::string what = test::errorOf(
      [&] {
        io::writeFileAtomically(path("out.bin"), [](const std::string& temp) {
          std::ofstream(temp, std::ios::binary) << std::string(100000, 'x');  // half a file ...
          throw Error(ErrorCode::Io, temp, "the encoder failed");             // ... then a failure
        });
      },
      ErrorCode::Io);
  EXPECT_EQ(read("out.bin"), "the old contents");
  EXPECT_EQ(names(), (std::vector<std::string>{"a.png", "b.png", "out.bin"})) << "a temporary was left";
  // The error names the target, not the hidden temporary.
  EXPECT_EQ(what, path("out.bin") + ": the encoder failed");
}

TEST_F(SafeWrites, AFloatTiffIsReplacedWholeThroughATemporaryThatIsThenGone) {
  io::writeFloatTiff(path("v.tif"), smallImage(1.0f));
  const auto inode = [&] {
    struct stat st {};
    ::stat(path("v.tif").c_str(), &st);
    return st.st_ino;
  };
  const auto before = inode();
  io::writeFloatTiff(path("v.tif"), smallImage(2.0f));
  EXPECT_NE(inode(), before) << "written in place, not renamed over";
  EXPECT_EQ(test::maxAbsDiff(io::readFloatTiffFile(path("v.tif")), smallImage(2.0f)), 0.0f);
  EXPECT_EQ(hiddenFiles(), 0u);
}

TEST_F(SafeWrites, AFolderThatCannotTakeATemporaryIsAnIoErrorNamingThePath) {
  const std::string what =
      test::errorOf([&] { io::writeFileChecked(path("missing/out.txt"), std::string("x")); }, ErrorCode::Io);
  EXPECT_NE(what.find("missing/out.txt: cannot open for writing: cannot create a temporary file"),
            std::string::npos)
      << what;
  fs::create_directories(path("dir.txt"));
  EXPECT_NE(test::errorOf([&] { io::writeFileChecked(path("dir.txt"), std::string("x")); }, ErrorCode::Io)
                .find("is a directory"),
            std::string::npos);
}

TEST_F(SafeWrites, FourConcurrentWritersToOneNameLeaveOneWholeFile) {
  // Writer 'a' writes 1 MiB of 'a', 'b' 2 MiB of 'b', and so on. Writing in
  // place, a shorter file written over a longer one keeps the longer one's
  // tail: the old writer gave a torn file in 25 of 40 such rounds.
  const std::size_t mib = 1u << 20;
  for (int round = 0; round < 20; ++round) {
    std::vector<std::thread> writers;
    for (char c : {'a', 'b', 'c', 'd'}) {
      writers.emplace_back([&, c] {
        io::writeFileChecked(path("shared.bin"), std::string(mib * static_cast<std::size_t>(c - 'a' + 1), c));
      });
    }
    for (std::thread& t : writers) t.join();
    const std::string got = read("shared.bin");
    ASSERT_FALSE(got.empty()) << "round " << round;
    EXPECT_EQ(got.size(), mib * static_cast<std::size_t>(got[0] - 'a' + 1))
        << "round " << round << ": a torn file";
    EXPECT_EQ(got.find_first_not_of(got[0]), std::string::npos) << "round " << round << ": a torn file";
  }
  EXPECT_EQ(hiddenFiles(), 0u);
}

TEST_F(SafeWrites, ASymlinkedOutputKeepsTheLinkAndReplacesTheFileItNames) {
  write("real.txt", "old");
  fs::create_symlink("real.txt", path("link.txt"));
  ::chmod(path("real.txt").c_str(), 0640);
  io::writeFileChecked(path("link.txt"), std::string("new"));
  EXPECT_TRUE(fs::is_symlink(path("link.txt")));
  EXPECT_EQ(read("real.txt"), "new");
  EXPECT_EQ(fs::status(path("real.txt")).permissions() & fs::perms::all,
            fs::perms::owner_read | fs::perms::owner_write | fs::perms::group_read)
      << "the old file's mode is kept";
}

TEST_F(SafeWrites, AnOutputGroupReplacesNothingUnlessEveryOutputWasWritten) {
  write("first.txt", "old first");
  write("second.txt", "old second");
  {
    io::OutputGroup group;
    io::writeFileChecked(path("first.txt"), std::string("new first"));
    EXPECT_EQ(read("first.txt"), "old first") << "staged, not yet renamed";
    EXPECT_THROW(io::writeFileAtomically(path("second.txt"),
                                         [](const std::string& temp) {
                                           throw Error(ErrorCode::Io, temp, "second output failed");
                                         }),
                 Error);
  }  // destroyed uncommitted, as when an error unwinds a command
  EXPECT_EQ(read("first.txt"), "old first");
  EXPECT_EQ(read("second.txt"), "old second");
  EXPECT_EQ(hiddenFiles(), 0u);
  {
    io::OutputGroup group;
    io::writeFileChecked(path("first.txt"), std::string("new first"));
    io::writeFileChecked(path("second.txt"), std::string("new second"));
    group.commit();
  }
  EXPECT_EQ(read("first.txt"), "new first");
  EXPECT_EQ(read("second.txt"), "new second");
  EXPECT_EQ(hiddenFiles(), 0u);
}

TEST_F(SafeWrites, ASecondOutputThatFailsLeavesTheFirstOutputsOldFile) {
  io::writeFloatTiff(path("v.tif"), smallImage(5.0f));
  const std::string before = read("v.tif");
  fs::create_directories(path("d.tif"));  // the direction output cannot be written
  expectRefused("frangi a.png v.tif --direction d.tif", "d.tif");
  EXPECT_TRUE(read("v.tif") == before) << "v.tif was replaced although --direction failed";
  EXPECT_EQ(hiddenFiles(), 0u);
  // The same command with a writable --direction replaces both.
  fs::remove(path("d.tif"));
  const test::CliRun ok = runBounded("frangi a.png v.tif --direction d.tif --backend cpu");
  ASSERT_EQ(ok.code, 0) << ok.err;
  EXPECT_FALSE(read("v.tif") == before);
  EXPECT_EQ(io::readFloatTiffFile(path("d.tif")).channels(), 2);
}

TEST_F(SafeWrites, MotionSegmentAndFlowOutputsAreAllOrNothing) {
  write("mask.png", "old mask");
  fs::create_directories(path("res.tif"));
  expectRefused("motion-segment a.png b.png mask.png --residual-out res.tif", "res.tif");
  EXPECT_EQ(read("mask.png"), "old mask");
  write("o.flo", "old flow");
  fs::create_directories(path("vis.png"));
  expectRefused("flow a.png b.png o.flo --visualize vis.png", "vis.png");
  EXPECT_EQ(read("o.flo"), "old flow");
  EXPECT_EQ(hiddenFiles(), 0u);
}

TEST_F(SafeWrites, AVideoReplacesTheOldFileOnlyAtClose) {
  write("v.avi", "old video");
  const cv::Mat frame(96, 128, CV_8UC3, cv::Scalar(10, 20, 30));
  try {
    auto sink = io::openPictureSink(path("v.avi"), 10.0, "overlay", "--overlay");
    sink->write(frame, 0);
    EXPECT_EQ(read("v.avi"), "old video") << "written in place";
  } catch (const Error& e) {
    GTEST_SKIP() << "this OpenCV build cannot write an MJPG .avi: " << e.what();
  }
  // Destroyed without close(), as when an error unwinds: the old file stays.
  EXPECT_EQ(read("v.avi"), "old video");
  EXPECT_EQ(hiddenFiles(), 0u);
  auto sink = io::openPictureSink(path("v.avi"), 10.0, "overlay", "--overlay");
  sink->write(frame, 0);
  sink->close();
  EXPECT_NE(read("v.avi"), "old video");
  EXPECT_GT(read("v.avi").size(), 100u);
  EXPECT_EQ(hiddenFiles(), 0u);
}

// --- distinct outputs ---

TEST_F(SafeWrites, EveryCommandWithOutputsRefusesAnOutputThatIsAnInput) {
  write("c.yml", "old camera");
  expectRefused("frangi a.png o.tif --direction o.tif", "one file cannot hold both");
  expectRefused("flow a.png b.png o.flo --overlay o.flo", "one file cannot hold both");
  expectRefusedAny("calibrate-mirror --image a.png --camera c.yml --grid 8x6 --spacing 30 --out c.yml",
                   "refusing to overwrite an input");
  expectRefusedAny("calibrate-mirror --image a.png --camera c.yml --grid 8x6 --spacing 30 --out a.png",
                   "refusing to overwrite an input");
  expectRefusedAny("calibrate-stereo --left a.png --right b.png --board 9x6 --square 1 --out b.png",
                   "refusing to overwrite an input");
  write("p.csv", "old points");
  expectRefusedAny("triangulate --rig c.yml --points p.csv --out p.csv", "refusing to overwrite an input");
  expectRefusedAny("triangulate --rig c.yml --points p.csv --out c.yml", "refusing to overwrite an input");
  expectRefusedAny("rectify --rig c.yml a.png a.png", "refusing to overwrite an input");
  expectRefusedAny("rectify --rig c.yml --left a.png --right b.png b.png", "refusing to overwrite an input");
  EXPECT_EQ(read("c.yml"), "old camera");
  EXPECT_EQ(read("p.csv"), "old points");
  EXPECT_FALSE(fs::exists(path("o.tif")));
  EXPECT_FALSE(fs::exists(path("o.flo")));
}

// --- the pixel cap ---

TEST_F(SafeWrites, HeadersGiveTheImageSizeWithoutDecoding) {
  cv::Mat img(96, 128, CV_8UC3, cv::Scalar(1, 2, 3));
  for (const char* ext : {".png", ".jpg", ".bmp", ".tif", ".pgm"}) {
    SCOPED_TRACE(ext);
    const std::string file = path(std::string("h") + ext);
    cv::Mat m = img;
    if (std::string(ext) == ".pgm") cv::cvtColor(img, m, cv::COLOR_BGR2GRAY);
    ASSERT_TRUE(cv::imwrite(file, m));
    const auto e = io::readImageHeaderExtent(file);
    ASSERT_TRUE(e.has_value());
    EXPECT_EQ(e->width, 128u);
    EXPECT_EQ(e->height, 96u);
  }
  write("huge.png", pngDeclaring(32000, 32000));
  const auto e = io::readImageHeaderExtent(path("huge.png"));
  ASSERT_TRUE(e.has_value());
  EXPECT_EQ(e->width, 32000u);
  write("unknown.xyz", "not an image at all");
  EXPECT_FALSE(io::readImageHeaderExtent(path("unknown.xyz")).has_value());
}

TEST_F(SafeWrites, APngDeclaring32000x32000IsRefusedFromItsHeader) {
  write("huge.png", pngDeclaring(32000, 32000));
  EXPECT_LT(fs::file_size(path("huge.png")), 100u);
  expectRefused("frangi huge.png o.tif", "32000x32000 = 1024000000 pixels, over the cap of 268435456");
  expectRefused("flow huge.png b.png o.flo", "over the cap");
  expectRefused("motion-segment a.png huge.png m.png", "over the cap");
  EXPECT_FALSE(fs::exists(path("o.tif")));
}

TEST_F(SafeWrites, MaxPixelsSetsTheCap) {
  expectRefused("frangi a.png o.tif --max-pixels 12287", "128x96 = 12288 pixels, over the cap of 12287");
  const test::CliRun ok = runBounded("frangi a.png o.tif --max-pixels 12288 --backend cpu");
  EXPECT_EQ(ok.code, 0) << ok.err;
  expectRefused("frangi a.png o.tif --max-pixels 0", "--max-pixels");
  expectRefused("frangi a.png o.tif --max-pixels 1e9", "expected a positive whole number");
  // Formats whose header is not read are capped after decoding.
  cv::Mat img(96, 128, CV_8U, cv::Scalar(7));
  ASSERT_TRUE(cv::imwrite(path("c.ras"), img));  // Sun raster: no header parser here
  EXPECT_FALSE(io::readImageHeaderExtent(path("c.ras")).has_value());
  io::setMaxImagePixels(1000);
  EXPECT_NE(test::errorOf([&] { io::readGrey(path("c.ras")); }, ErrorCode::InvalidImage).find("over the cap"),
            std::string::npos);
}

TEST_F(SafeWrites, EveryCommandThatReadsImagesTakesMaxPixels) {
  for (const char* command : {"frangi", "flow", "motion-segment", "validate", "bench", "demo", "rectify",
                              "eval-flow", "calibrate-mirror", "calibrate-stereo"}) {
    const test::CliRun r = runBounded(std::string(command) + " --help");
    EXPECT_EQ(r.code, 0) << command << ": " << r.err;
    EXPECT_NE(r.out.find("\n  --max-pixels N"), std::string::npos) << command << " --help:\n" << r.out;
  }
}

// --- float TIFF bounds ---

TEST_F(SafeWrites, ASmallTiffClaimingAHugeImageIsRefusedBeforeAllocating) {
  // 16383 x 16383 x 2 floats (2.1 GB) within the pixel cap, in a file of a
  // few hundred bytes.
  write("lie.tif", tiffDeclaring(16383, 16383, 2, 300));
  EXPECT_LT(fs::file_size(path("lie.tif")), 600u);
  const std::string what = test::errorOf([&] { io::readFloatTiffFile(path("lie.tif")); }, ErrorCode::Io);
  EXPECT_NE(what.find("truncated TIFF: the header declares 16383x16383 pixels"), std::string::npos) << what;
  // The command line refuses it too, under a 1 GB address-space limit that a
  // 2.1 GB allocation would break.
  const test::CliRun r = test::runCommand(
      "cd '" + dir_.string() + "' && ulimit -v 1000000 && " + binary_ + " frangi lie.tif o.tif --backend cpu",
      dir_);
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("truncated TIFF"), std::string::npos) << r.err;
  // Over the pixel cap, the header alone refuses it.
  write("wide.tif", tiffDeclaring(60000, 60000, 1, 300));
  EXPECT_NE(test::errorOf([&] { io::readFloatTiffFile(path("wide.tif")); }, ErrorCode::InvalidImage)
                .find("over the cap"),
            std::string::npos);
}

TEST_F(SafeWrites, ATruncatedFloatTiffIsRefusedAndAWholeOneReads) {
  io::writeFloatTiff(path("whole.tif"), smallImage(3.0f));
  EXPECT_EQ(test::maxAbsDiff(io::readFloatTiffFile(path("whole.tif")), smallImage(3.0f)), 0.0f);
  // The directory is written after the strips; cut strips out of the middle
  // by keeping the header and the directory but a short file.
  write("small.tif", tiffDeclaring(128, 96, 1, 128 * 96 * 4));
  EXPECT_EQ(io::readFloatTiffFile(path("small.tif")).width(), 128);
  write("short.tif", tiffDeclaring(128, 96, 1, 128 * 40 * 4));
  const std::string what = test::errorOf([&] { io::readFloatTiffFile(path("short.tif")); }, ErrorCode::Io);
  EXPECT_NE(what.find("truncated TIFF"), std::string::npos) << what;
}
