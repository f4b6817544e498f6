// The frame input layer (strand/io/frame_source.hpp and friends): one test
// per INPUT form (image, glob, folder, video, camera), ranges, timestamps,
// stereo (two streams, sbs, tb, catadioptric), the decode thread (early stop
// with a full queue, errors at their frame), natural sort and wildcards.
// Files are written under the build tree (STRAND_TEST_TMP_DIR); nothing
// depends on timing: the decode-thread tests wait on the decoder's progress,
// and a watchdog turns a hang into a failure instead of a ctest timeout.
#include <gtest/gtest.h>

#include <unistd.h>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>
#include <thread>

#include "strand/error.hpp"
#include "strand/geometry/catadioptric_input.hpp"
#include "strand/io/bounded_queue.hpp"
#include "strand/io/frame_source.hpp"
#include "strand/io/glob.hpp"
#include "strand/io/input.hpp"
#include "strand/io/natural_sort.hpp"
#include "strand/io/prefetch_source.hpp"
#include "strand/io/stereo_source.hpp"
#include "support/test_support.hpp"

using namespace strand;
namespace fs = std::filesystem;

using strand::test::errorOf;

namespace {

bool contains(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

std::vector<io::Frame> drain(io::FrameSource& source) {
  std::vector<io::Frame> frames;
  while (auto f = source.next()) frames.push_back(std::move(*f));
  return frames;
}

std::vector<int> indices(const std::vector<io::Frame>& frames) {
  std::vector<int> out;
  for (const auto& f : frames) out.push_back(f.index);
  return out;
}

int meanOf(const cv::Mat& m) {
  return static_cast<int>(std::lround(cv::mean(m)[0]));
}

class FrameSourceTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::path(STRAND_TEST_TMP_DIR) /
           (std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()) + "_" +
            std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  // A flat 8-bit BGR image of the given value (or another type/size).
  std::string writeImage(const std::string& name, int value, cv::Size size = {64, 48},
                         int type = CV_8UC3) const {
    fs::create_directories(fs::path(path(name)).parent_path());
    const cv::Mat m(size, type, cv::Scalar::all(value));
    EXPECT_TRUE(cv::imwrite(path(name), m)) << name;
    return path(name);
  }
  std::string writeMat(const std::string& name, const cv::Mat& m) const {
    EXPECT_TRUE(cv::imwrite(path(name), m)) << name;
    return path(name);
  }
  // frames/0.png ... frames/(n-1).png, frame k of value 10 k.
  std::string writeSequence(const std::string& folder, int n, cv::Size size = {64, 48}) const {
    for (int k = 0; k < n; ++k) writeImage(folder + "/" + std::to_string(k) + ".png", 10 * k, size);
    return path(folder);
  }
  // An MJPG .avi of n flat frames, frame k of value 20 + 30 k, at 25 fps.
  // Returns "" when this OpenCV cannot write one.
  std::string writeVideo(const std::string& name, int n, cv::Size size = {64, 48}) const {
    cv::VideoWriter writer(path(name), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 25.0, size);
    if (!writer.isOpened()) return {};
    for (int k = 0; k < n; ++k) writer.write(cv::Mat(size, CV_8UC3, cv::Scalar::all(20 + 30 * k)));
    writer.release();
    return path(name);
  }

  fs::path dir_;
};

#define REQUIRE_VIDEO(var)                                                                                   \
  if ((var).empty())                                                                                         \
  GTEST_SKIP() << "this OpenCV build cannot open a cv::VideoWriter for MJPG in .avi (no FFmpeg or built-in " \
                  "MJPEG writer), so there is no video to read"

io::SourceOptions withRange(int start, std::optional<int> count, int step) {
  io::SourceOptions o;
  o.range.start = start;
  o.range.count = count;
  o.range.step = step;
  return o;
}

// Aborts the test binary with a message when not destroyed within `limit`:
// a deadlock shows as a named failure, not as a ten-minute ctest timeout.
// The limit matters only when something hangs; passing runs never wait on it.
class Watchdog {
 public:
  Watchdog(std::chrono::seconds limit, std::string what)
      : thread_([limit, what = std::move(what)](std::stop_token stop) {
          std::mutex m;
          std::condition_variable_any cv;
          std::unique_lock lock(m);
          cv.wait_for(lock, stop, limit, [] { return false; });
          if (!stop.stop_requested()) {
            std::fprintf(stderr, "watchdog: %s did not finish in %lld s (deadlock?)\n", what.c_str(),
                         static_cast<long long>(limit.count()));
            std::abort();
          }
        }) {}

 private:
  std::jthread thread_;
};

// A synthetic source for the decode thread: frame k is a 4x4 image of value
// k; it throws at frame failAt and ends after `length` frames (unbounded when
// unset). The state outlives the source, which the PrefetchSource owns.
struct CountingState {
  std::mutex mutex;
  std::condition_variable cv;
  int produced = 0;
  void waitFor(int n) {
    std::unique_lock lock(mutex);
    cv.wait(lock, [&] { return produced >= n; });
  }
  int count() {
    std::lock_guard lock(mutex);
    return produced;
  }
};

class CountingSource : public io::FrameSource {
 public:
  CountingSource(std::shared_ptr<CountingState> state, int failAt = -1, std::optional<int> length = {})
      : FrameSource(io::SourceInfo{"counting", io::InputKind::Video, length}),
        state_(std::move(state)),
        failAt_(failAt),
        length_(length) {}

  std::optional<io::Frame> next() override {
    std::lock_guard lock(state_->mutex);
    const int k = state_->produced;
    if (length_ && k == *length_) return std::nullopt;
    if (k == failAt_) throw Error(ErrorCode::Io, "counting", "frame " + std::to_string(k) + " is broken");
    io::Frame f;
    f.index = k;
    f.image = cv::Mat(4, 4, CV_8UC1, cv::Scalar(k));
    ++state_->produced;
    state_->cv.notify_all();
    return f;
  }

 private:
  std::shared_ptr<CountingState> state_;
  int failAt_;
  std::optional<int> length_;
};

}  // namespace

// ---------------------------------------------------------------- natural sort, wildcards

TEST(NaturalSort, NumbersCompareByValue) {
  EXPECT_TRUE(io::naturalLess("2.png", "10.png"));
  EXPECT_FALSE(io::naturalLess("10.png", "2.png"));
  EXPECT_TRUE(io::naturalLess("frame_9.png", "frame_10.png"));
  EXPECT_TRUE(io::naturalLess("a", "a1"));  // a prefix first
  EXPECT_TRUE(io::naturalLess("img2_5", "img2_10"));
  EXPECT_TRUE(io::naturalLess("x99", "x123456789012345678901234567890"));  // no integer overflow
  EXPECT_TRUE(io::naturalLess("apple", "Banana"));                         // case-insensitive
  EXPECT_FALSE(io::naturalLess("a", "a"));                                 // irreflexive
}

TEST(NaturalSort, TiesAreDeterministic) {
  // Equal by value and case: fewer leading zeros first, then byte order.
  EXPECT_TRUE(io::naturalLess("img1", "img01"));
  EXPECT_FALSE(io::naturalLess("img01", "img1"));
  EXPECT_TRUE(io::naturalLess("A.png", "a.png"));
  EXPECT_FALSE(io::naturalLess("a.png", "A.png"));
  std::vector<std::string> names = {"10.png", "b.png", "2.png", "1.png",
                                    "01.png", "B.png", "0.png", "20.png"};
  io::naturalSort(names);
  EXPECT_EQ(names, (std::vector<std::string>{"0.png", "1.png", "01.png", "2.png", "10.png", "20.png", "B.png",
                                             "b.png"}));
}

TEST(Wildcards, ShellRules) {
  EXPECT_TRUE(io::wildcardMatch("*.png", "a.png"));
  EXPECT_FALSE(io::wildcardMatch("*.png", "a.jpg"));
  EXPECT_FALSE(io::wildcardMatch("*.png", ".hidden.png"));
  EXPECT_TRUE(io::wildcardMatch(".*.png", ".hidden.png"));
  EXPECT_TRUE(io::wildcardMatch("f?.png", "f1.png"));
  EXPECT_FALSE(io::wildcardMatch("f?.png", "f12.png"));
  EXPECT_TRUE(io::wildcardMatch("f[0-9].png", "f5.png"));
  EXPECT_FALSE(io::wildcardMatch("f[!0-9].png", "f5.png"));
  EXPECT_TRUE(io::wildcardMatch("f[!0-9].png", "fx.png"));
  EXPECT_TRUE(io::wildcardMatch("a*b*c", "axxbyyc"));
  EXPECT_FALSE(io::wildcardMatch("a*b", "abc"));
  EXPECT_TRUE(io::wildcardMatch("[", "["));  // an unclosed '[' is literal
  EXPECT_TRUE(io::hasWildcards("dir/*.png"));
  EXPECT_FALSE(io::hasWildcards("dir/1.png"));
}

// ---------------------------------------------------------------- INPUT forms

TEST_F(FrameSourceTest, ImageFile) {
  const std::string file = writeImage("one.png", 77);
  const io::Input in = io::resolveInput(file);
  EXPECT_EQ(in.kind, io::InputKind::Image);
  auto source = io::openSource(file);
  EXPECT_EQ(source->info().kind, io::InputKind::Image);
  EXPECT_EQ(source->info().frames, 1);
  const auto frames = drain(*source);
  ASSERT_EQ(frames.size(), 1u);
  EXPECT_EQ(frames[0].index, 0);
  EXPECT_EQ(frames[0].path, file);
  EXPECT_EQ(frames[0].image.type(), CV_8UC3);
  EXPECT_EQ(meanOf(frames[0].image), 77);
  const Image grey = frames[0].grey();
  EXPECT_EQ(grey.width(), 64);
  EXPECT_NEAR(grey.at(5, 5), 77.0f / 255.0f, 1e-6f);
  EXPECT_FALSE(source->next());  // stays finished
}

TEST_F(FrameSourceTest, SixteenBitImageIsDeliveredAsDecoded) {
  const std::string file = writeMat("deep.png", cv::Mat(48, 64, CV_16UC1, cv::Scalar(40000)));
  auto source = io::openSource(file);
  auto frame = source->next();
  ASSERT_TRUE(frame);
  EXPECT_EQ(frame->image.type(), CV_16UC1);
  EXPECT_NEAR(frame->grey().at(0, 0), 40000.0f / 65535.0f, 1e-6f);
}

TEST_F(FrameSourceTest, GlobInNaturalOrder) {
  for (int k : {10, 2, 1}) writeImage("seq/f" + std::to_string(k) + ".png", k);
  writeImage("seq/other.jpg", 99);
  const std::string pattern = path("seq/f*.png");
  const io::Input in = io::resolveInput(pattern);
  EXPECT_EQ(in.kind, io::InputKind::Sequence);
  auto source = io::openSource(pattern);
  EXPECT_EQ(source->info().name, pattern);
  const auto frames = drain(*source);
  ASSERT_EQ(frames.size(), 3u);
  EXPECT_EQ(indices(frames), (std::vector<int>{0, 1, 2}));
  EXPECT_EQ(meanOf(frames[0].image), 1);
  EXPECT_EQ(meanOf(frames[1].image), 2);
  EXPECT_EQ(meanOf(frames[2].image), 10);
  EXPECT_EQ(frames[2].path, path("seq/f10.png"));
}

TEST_F(FrameSourceTest, FolderInNaturalOrderSkipsOtherFiles) {
  for (int k : {10, 2, 1, 20}) writeImage("dir/" + std::to_string(k) + ".png", k);
  std::ofstream(path("dir/notes.txt")) << "not an image";
  writeImage("dir/.hidden.png", 200);
  fs::create_directories(path("dir/sub.png"));  // a folder is not a frame
  const io::Input in = io::resolveInput(path("dir"));
  EXPECT_EQ(in.kind, io::InputKind::Sequence);
  ASSERT_EQ(in.files.size(), 4u);
  auto source = io::openSource(path("dir"));
  std::vector<int> values;
  for (const auto& f : drain(*source)) values.push_back(meanOf(f.image));
  EXPECT_EQ(values, (std::vector<int>{1, 2, 10, 20}));
}

TEST_F(FrameSourceTest, Video) {
  const std::string video = writeVideo("clip.avi", 6);
  REQUIRE_VIDEO(video);
  EXPECT_EQ(io::resolveInput(video).kind, io::InputKind::Video);
  auto source = io::openSource(video);
  EXPECT_EQ(source->info().kind, io::InputKind::Video);
  const auto frames = drain(*source);
  ASSERT_EQ(frames.size(), 6u);
  for (int k = 0; k < 6; ++k) {
    EXPECT_EQ(frames[k].index, k);
    EXPECT_EQ(frames[k].image.size(), cv::Size(64, 48));
    EXPECT_EQ(frames[k].image.type(), CV_8UC3);
    // MJPG is lossy; flat frames come back within a few levels. All six
    // frames are held at once: each owns its pixels.
    EXPECT_NEAR(meanOf(frames[k].image), 20 + 30 * k, 4) << "frame " << k;
    EXPECT_TRUE(frames[k].path.empty());
  }
}

TEST_F(FrameSourceTest, CameraThatCannotBeOpened) {
  const std::string msg = errorOf([] { io::openSource("camera:99"); }, ErrorCode::Io);
  EXPECT_TRUE(contains(msg, "cannot open camera 99")) << msg;
  EXPECT_TRUE(
      contains(errorOf([] { io::resolveInput("camera:x"); }, ErrorCode::InvalidArgument), "camera:N"));
  EXPECT_TRUE(
      contains(errorOf([] { io::resolveInput("camera:-1"); }, ErrorCode::InvalidArgument), "camera:N"));
  const io::Input in = io::resolveInput("camera:3");
  EXPECT_EQ(in.kind, io::InputKind::Camera);
  EXPECT_EQ(in.camera, 3);
}

// ---------------------------------------------------------------- errors that name what is wrong

TEST_F(FrameSourceTest, VideoThatCannotBeOpenedSaysSo) {
  std::ofstream(path("broken.mp4")) << "this is not a video";
  const std::string msg = errorOf([&] { io::openSource(path("broken.mp4")); }, ErrorCode::Io);
  EXPECT_TRUE(contains(msg, "cannot open video")) << msg;
  EXPECT_TRUE(contains(msg, path("broken.mp4"))) << msg;
  EXPECT_FALSE(contains(msg, "corrupt image")) << msg;
}

TEST_F(FrameSourceTest, MissingFileEmptyGlobEmptyFolder) {
  std::string msg = errorOf([&] { io::openSource(path("nope.png")); }, ErrorCode::Io);
  EXPECT_TRUE(contains(msg, path("nope.png")) && contains(msg, "no such file")) << msg;
  msg = errorOf([&] { io::openSource(path("nope.mp4")); }, ErrorCode::Io);
  EXPECT_TRUE(contains(msg, "no such file")) << msg;

  writeImage("seq/1.png", 1);
  msg = errorOf([&] { io::openSource(path("seq/*.jpg")); }, ErrorCode::Io);
  EXPECT_TRUE(contains(msg, path("seq/*.jpg")) && contains(msg, "no file matches")) << msg;
  msg = errorOf([&] { io::openSource(path("absent/*.png")); }, ErrorCode::Io);
  EXPECT_TRUE(contains(msg, path("absent/*.png")) && contains(msg, "no such folder")) << msg;
  msg = errorOf([&] { io::openSource(path("*/1.png")); }, ErrorCode::InvalidArgument);
  EXPECT_TRUE(contains(msg, "file name only")) << msg;

  fs::create_directories(path("empty"));
  std::ofstream(path("empty/readme.txt")) << "x";
  msg = errorOf([&] { io::openSource(path("empty")); }, ErrorCode::Io);
  EXPECT_TRUE(contains(msg, path("empty")) && contains(msg, "no image files")) << msg;
  EXPECT_TRUE(contains(errorOf([] { io::openSource(""); }, ErrorCode::InvalidArgument), "empty"));
}

TEST_F(FrameSourceTest, SizeOrTypeChangeMidStreamNamesTheFrame) {
  writeImage("size/0.png", 1);
  writeImage("size/1.png", 2);
  writeImage("size/2.png", 3, {32, 24});
  auto source = io::openSource(path("size"));
  ASSERT_TRUE(source->next());
  ASSERT_TRUE(source->next());
  std::string msg = errorOf([&] { source->next(); }, ErrorCode::InvalidImage);
  EXPECT_TRUE(contains(msg, "frame 2") && contains(msg, "32x24 8UC3") && contains(msg, "64x48 8UC3") &&
              contains(msg, "frame 0"))
      << msg;
  EXPECT_TRUE(contains(msg, "2.png")) << msg;

  writeImage("type/0.png", 1);
  writeImage("type/1.png", 2, {64, 48}, CV_8UC1);
  source = io::openSource(path("type"));
  ASSERT_TRUE(source->next());
  msg = errorOf([&] { source->next(); }, ErrorCode::InvalidImage);
  EXPECT_TRUE(contains(msg, "frame 1") && contains(msg, "8UC1") && contains(msg, "8UC3")) << msg;
}

// ---------------------------------------------------------------- ranges

TEST_F(FrameSourceTest, RangeOfASequence) {
  writeSequence("seq", 10);
  auto source = io::openSource(path("seq"), withRange(2, 3, 3));
  EXPECT_EQ(source->info().frames, 3);
  const auto frames = drain(*source);
  EXPECT_EQ(indices(frames), (std::vector<int>{2, 5, 8}));
  ASSERT_EQ(frames.size(), 3u);
  EXPECT_EQ(meanOf(frames[1].image), 50);
  EXPECT_EQ(frames[1].path, path("seq/5.png"));

  source = io::openSource(path("seq"), withRange(7, std::nullopt, 2));  // to the end
  EXPECT_EQ(source->info().frames, 2);
  EXPECT_EQ(indices(drain(*source)), (std::vector<int>{7, 9}));
}

TEST_F(FrameSourceTest, RangePastTheEndOfASequenceNamesTheFrame) {
  writeSequence("seq", 10);
  std::string msg = errorOf([&] { io::openSource(path("seq"), withRange(2, 4, 3)); }, ErrorCode::Io);
  EXPECT_TRUE(contains(msg, "frame 11") && contains(msg, "frame 9")) << msg;
  msg = errorOf([&] { io::openSource(path("seq"), withRange(10, std::nullopt, 1)); }, ErrorCode::Io);
  EXPECT_TRUE(contains(msg, "starts at frame 10") && contains(msg, "10 frames")) << msg;
}

TEST_F(FrameSourceTest, RangeOfAVideo) {
  const std::string video = writeVideo("clip.avi", 6);
  REQUIRE_VIDEO(video);
  auto source = io::openSource(video, withRange(1, 2, 2));
  const auto frames = drain(*source);
  EXPECT_EQ(indices(frames), (std::vector<int>{1, 3}));
  ASSERT_EQ(frames.size(), 2u);
  EXPECT_NEAR(meanOf(frames[0].image), 50, 4);
  EXPECT_NEAR(meanOf(frames[1].image), 110, 4);
  source = io::openSource(video, withRange(4, std::nullopt, 1));
  EXPECT_EQ(indices(drain(*source)), (std::vector<int>{4, 5}));
}

TEST_F(FrameSourceTest, VideoThatEndsBeforeTheRangeNamesTheFrame) {
  const std::string video = writeVideo("clip.avi", 6);
  REQUIRE_VIDEO(video);
  // Frames 1, 3, 5 exist; 7 does not.
  auto source = io::openSource(video, withRange(1, 4, 2));
  for (int k = 0; k < 3; ++k) ASSERT_TRUE(source->next()) << k;
  std::string msg = errorOf([&] { source->next(); }, ErrorCode::Io);
  EXPECT_TRUE(contains(msg, "frame 7") && contains(msg, "ended after frame 5") && contains(msg, video))
      << msg;
  EXPECT_TRUE(contains(errorOf([&] { source->next(); }, ErrorCode::Io), "frame 7"));  // the error stays

  source = io::openSource(video, withRange(10, std::nullopt, 1));
  msg = errorOf([&] { source->next(); }, ErrorCode::Io);
  EXPECT_TRUE(contains(msg, "starts at frame 10") && contains(msg, "6 frames")) << msg;
}

TEST_F(FrameSourceTest, BadRangeValues) {
  writeSequence("seq", 3);
  const std::string seq = path("seq");
  EXPECT_TRUE(contains(
      errorOf([&] { io::openSource(seq, withRange(-1, std::nullopt, 1)); }, ErrorCode::InvalidArgument),
      "start"));
  EXPECT_TRUE(contains(errorOf([&] { io::openSource(seq, withRange(0, 0, 1)); }, ErrorCode::InvalidArgument),
                       "count"));
  EXPECT_TRUE(contains(
      errorOf([&] { io::openSource(seq, withRange(0, std::nullopt, 0)); }, ErrorCode::InvalidArgument),
      "step"));
  EXPECT_TRUE(
      contains(errorOf([&] { io::openSource(seq, withRange(1, 2000000000, 2)); }, ErrorCode::InvalidArgument),
               "count"));
  io::SourceOptions o;
  o.fps = -5;
  EXPECT_TRUE(contains(errorOf([&] { io::openSource(seq, o); }, ErrorCode::InvalidArgument), "fps"));
  o = {};
  o.queueCapacity = -1;
  EXPECT_TRUE(contains(errorOf([&] { io::openSource(seq, o); }, ErrorCode::InvalidArgument), "queue"));
}

// ---------------------------------------------------------------- timestamps

TEST_F(FrameSourceTest, ImageTimestampsFromFps) {
  writeSequence("seq", 4);
  auto source = io::openSource(path("seq"));  // kDefaultFps
  auto frames = drain(*source);
  ASSERT_EQ(frames.size(), 4u);
  for (const auto& f : frames) EXPECT_DOUBLE_EQ(f.timestampMs, f.index * 1000.0 / io::kDefaultFps);

  io::SourceOptions o = withRange(1, std::nullopt, 2);
  o.fps = 10;
  frames = drain(*io::openSource(path("seq"), o));
  ASSERT_EQ(frames.size(), 2u);
  EXPECT_DOUBLE_EQ(frames[0].timestampMs, 100.0);
  EXPECT_DOUBLE_EQ(frames[1].timestampMs, 300.0);
}

TEST_F(FrameSourceTest, VideoTimestampsAreMonotoneAndFromTheContainer) {
  const std::string video = writeVideo("clip.avi", 6);
  REQUIRE_VIDEO(video);
  io::SourceOptions o;
  o.fps = 10;  // a fallback only: the container's 25 fps timing wins
  const auto frames = drain(*io::openSource(video, o));
  ASSERT_EQ(frames.size(), 6u);
  EXPECT_GE(frames[0].timestampMs, 0.0);
  for (std::size_t k = 1; k < frames.size(); ++k) {
    EXPECT_GT(frames[k].timestampMs, frames[k - 1].timestampMs) << "frame " << k;
    EXPECT_NEAR(frames[k].timestampMs - frames[k - 1].timestampMs, 40.0, 1.0) << "frame " << k;
  }
}

// ---------------------------------------------------------------- stereo

TEST_F(FrameSourceTest, StereoTwoStreams) {
  for (int k = 0; k < 3; ++k) {
    writeImage("left/" + std::to_string(k) + ".png", 10 + k);
    writeImage("right/" + std::to_string(k) + ".png", 100 + k);
  }
  auto stereo = io::openStereo(path("left"), path("right"), withRange(1, std::nullopt, 1));
  std::vector<int> idx;
  while (auto pair = stereo->next()) {
    idx.push_back(pair->index);
    EXPECT_EQ(meanOf(pair->left), 10 + pair->index);
    EXPECT_EQ(meanOf(pair->right), 100 + pair->index);
    EXPECT_DOUBLE_EQ(pair->timestampMs, pair->index * 1000.0 / io::kDefaultFps);
    EXPECT_NEAR(pair->rightGrey().at(0, 0), (100 + pair->index) / 255.0f, 1e-6f);
  }
  EXPECT_EQ(idx, (std::vector<int>{1, 2}));
}

TEST_F(FrameSourceTest, StereoTwoStreamsMismatchesNameTheFrame) {
  for (int k = 0; k < 3; ++k) writeImage("left/" + std::to_string(k) + ".png", k);
  for (int k = 0; k < 2; ++k) writeImage("short/" + std::to_string(k) + ".png", k);
  for (int k = 0; k < 3; ++k) writeImage("narrow/" + std::to_string(k) + ".png", k, {32, 48});

  auto stereo = io::openStereo(path("left"), path("short"));
  ASSERT_TRUE(stereo->next());
  ASSERT_TRUE(stereo->next());
  std::string msg = errorOf([&] { stereo->next(); }, ErrorCode::Io);
  EXPECT_TRUE(contains(msg, "frame 2") && contains(msg, "right stream") && contains(msg, path("short")))
      << msg;

  stereo = io::openStereo(path("short"), path("left"));
  ASSERT_TRUE(stereo->next());
  ASSERT_TRUE(stereo->next());
  msg = errorOf([&] { stereo->next(); }, ErrorCode::Io);
  EXPECT_TRUE(contains(msg, "frame 2") && contains(msg, "left stream")) << msg;

  stereo = io::openStereo(path("left"), path("narrow"));
  msg = errorOf([&] { stereo->next(); }, ErrorCode::InvalidImage);
  EXPECT_TRUE(contains(msg, "frame 0") && contains(msg, "64x48") && contains(msg, "32x48")) << msg;
}

TEST_F(FrameSourceTest, StereoSideBySideAndTopBottom) {
  cv::Mat sbs(48, 64, CV_8UC3, cv::Scalar::all(10));
  sbs(cv::Rect(32, 0, 32, 48)).setTo(cv::Scalar::all(200));
  const std::string sbsFile = writeMat("sbs.png", sbs);
  auto stereo = io::openStereo(sbsFile, io::parseStereoLayout("sbs"));
  auto pair = stereo->next();
  ASSERT_TRUE(pair);
  EXPECT_EQ(pair->left.size(), cv::Size(32, 48));
  EXPECT_EQ(pair->right.size(), cv::Size(32, 48));
  EXPECT_EQ(meanOf(pair->left), 10);
  EXPECT_EQ(meanOf(pair->right), 200);
  EXPECT_FALSE(stereo->next());

  cv::Mat tb(48, 64, CV_8UC1, cv::Scalar(30));
  tb(cv::Rect(0, 24, 64, 24)).setTo(cv::Scalar(90));
  stereo = io::openStereo(writeMat("tb.png", tb), io::StereoLayout::TopBottom);
  pair = stereo->next();
  ASSERT_TRUE(pair);
  EXPECT_EQ(pair->left.size(), cv::Size(64, 24));
  EXPECT_EQ(meanOf(pair->left), 30);
  EXPECT_EQ(meanOf(pair->right), 90);

  std::string msg = errorOf(
      [&] {
        io::openStereo(writeImage("odd.png", 1, {65, 48}), io::StereoLayout::SideBySide)->next();
      },
      ErrorCode::InvalidImage);
  EXPECT_TRUE(contains(msg, "65") && contains(msg, "odd") && contains(msg, "frame 0")) << msg;
  msg = errorOf(
      [&] {
        io::openStereo(writeImage("oddtb.png", 1, {64, 47}), io::StereoLayout::TopBottom)->next();
      },
      ErrorCode::InvalidImage);
  EXPECT_TRUE(contains(msg, "47") && contains(msg, "odd")) << msg;
  EXPECT_TRUE(
      contains(errorOf([] { io::parseStereoLayout("lr"); }, ErrorCode::InvalidArgument), "sbs or tb"));
}

TEST_F(FrameSourceTest, StereoCatadioptricRects) {
  cv::Mat frame(48, 64, CV_8UC1);
  for (int x = 0; x < 64; ++x) frame.col(x).setTo(cv::Scalar(3 * x));
  const std::string file = writeMat("cata.png", frame);

  io::CatadioptricRects rects{cv::Rect(0, 0, 40, 48), cv::Rect(40, 0, 24, 48), false};
  auto pair = io::openStereo(file, rects)->next();
  ASSERT_TRUE(pair);
  EXPECT_EQ(pair->left.size(), cv::Size(40, 48));
  EXPECT_EQ(pair->right.size(), cv::Size(24, 48));
  EXPECT_EQ(pair->left.at<unsigned char>(0, 0), 0);
  EXPECT_EQ(pair->right.at<unsigned char>(0, 0), 3 * 40);

  rects.flipMirror = true;  // the mirror view reads like a direct one: column 0 is frame column 63
  pair = io::openStereo(file, rects)->next();
  ASSERT_TRUE(pair);
  EXPECT_EQ(pair->right.at<unsigned char>(0, 0), 3 * 63);
  EXPECT_EQ(pair->right.at<unsigned char>(0, 23), 3 * 40);

  rects.mirror = cv::Rect(40, 0, 30, 48);  // past the right edge
  std::string msg = errorOf([&] { io::openStereo(file, rects)->next(); }, ErrorCode::InvalidArgument);
  EXPECT_TRUE(contains(msg, "mirror rect") && contains(msg, "64x48") && contains(msg, "frame 0")) << msg;
  rects.mirror = cv::Rect(30, 0, 20, 48);  // overlaps the direct view
  msg = errorOf([&] { io::openStereo(file, rects)->next(); }, ErrorCode::InvalidArgument);
  EXPECT_TRUE(contains(msg, "overlap")) << msg;
}

TEST_F(FrameSourceTest, StereoCatadioptricFromGeometryRegions) {
  cv::Mat frame(48, 64, CV_8UC1);
  for (int x = 0; x < 64; ++x) frame.col(x).setTo(cv::Scalar(3 * x));
  const std::string file = writeMat("cata.png", frame);
  const auto rects = geometry::toCatadioptricRects(geometry::defaultRegions({64, 48}), true);
  EXPECT_EQ(rects.direct, cv::Rect(0, 0, 32, 48));
  EXPECT_EQ(rects.mirror, cv::Rect(32, 0, 32, 48));
  EXPECT_TRUE(rects.flipMirror);

  // The default split for whatever size the frames have; mirror on the left.
  auto pair = io::splitStream(io::openSource(file), geometry::defaultCatadioptricRects(false))->next();
  ASSERT_TRUE(pair);
  EXPECT_EQ(pair->left.at<unsigned char>(0, 0), 3 * 32);  // direct view: the right half
  EXPECT_EQ(pair->right.at<unsigned char>(0, 0), 0);      // mirror view: the left half
}

// ---------------------------------------------------------------- the decode thread

TEST(BoundedQueue, FifoAndStoppablePush) {
  Watchdog watchdog(std::chrono::seconds(60), "FifoAndStoppablePush");
  io::BoundedQueue<int> queue(2);
  std::stop_source running, stopped;
  stopped.request_stop();
  EXPECT_TRUE(queue.push(1, running.get_token()));
  EXPECT_TRUE(queue.push(2, running.get_token()));
  EXPECT_FALSE(queue.push(3, stopped.get_token()));  // full and stopped: returns instead of waiting
  EXPECT_EQ(queue.size(), 2u);
  EXPECT_EQ(queue.pop(), 1);
  EXPECT_EQ(queue.pop(), 2);
  EXPECT_EQ(queue.size(), 0u);
  EXPECT_TRUE(contains(errorOf([] { io::BoundedQueue<int> q(0); }, ErrorCode::InvalidArgument), "capacity"));
}

TEST(PrefetchSource, EarlyStopWithAFullQueueDoesNotHang) {
  Watchdog watchdog(std::chrono::seconds(60), "EarlyStopWithAFullQueueDoesNotHang");
  auto state = std::make_shared<CountingState>();
  constexpr int kCapacity = 2;
  std::optional<io::Frame> first;
  {
    io::PrefetchSource source(std::make_unique<CountingSource>(state), kCapacity);  // an endless source
    first = source.next();
    ASSERT_TRUE(first);
    // One frame taken, kCapacity queued, one more decoded and waiting for
    // room: the decoder is (or is about to be) blocked on the full queue.
    state->waitFor(1 + kCapacity + 1);
  }  // the consumer stops early: ~PrefetchSource must wake the decoder and join it
  // The queue bounded the decoder: it never ran further ahead.
  EXPECT_EQ(state->count(), 1 + kCapacity + 1);
  EXPECT_EQ(first->index, 0);  // a delivered frame outlives its source
  EXPECT_EQ(first->image.at<unsigned char>(0, 0), 0);
}

TEST(PrefetchSource, ErrorReachesTheConsumerAtItsFrame) {
  auto state = std::make_shared<CountingState>();
  io::PrefetchSource source(std::make_unique<CountingSource>(state, /*failAt=*/2), 4);
  EXPECT_EQ(source.info().name, "counting");
  auto f0 = source.next();
  auto f1 = source.next();
  ASSERT_TRUE(f0 && f1);
  EXPECT_EQ(f0->index, 0);
  EXPECT_EQ(f1->index, 1);
  EXPECT_TRUE(contains(errorOf([&] { source.next(); }, ErrorCode::Io), "frame 2 is broken"));
  EXPECT_TRUE(contains(errorOf([&] { source.next(); }, ErrorCode::Io), "frame 2 is broken"));  // sticky
}

TEST(PrefetchSource, EndOfStream) {
  auto state = std::make_shared<CountingState>();
  io::PrefetchSource source(std::make_unique<CountingSource>(state, -1, 3), 1);
  EXPECT_EQ(source.info().frames, 3);
  std::vector<int> got;
  while (auto f = source.next()) got.push_back(f->index);
  EXPECT_EQ(got, (std::vector<int>{0, 1, 2}));
  EXPECT_FALSE(source.next());
  EXPECT_TRUE(contains(errorOf([] { io::PrefetchSource(nullptr); }, ErrorCode::InvalidArgument), "null"));
  EXPECT_TRUE(contains(errorOf([&] { io::PrefetchSource(std::make_unique<CountingSource>(state), 0); },
                               ErrorCode::InvalidArgument),
                       "capacity"));
}

TEST_F(FrameSourceTest, CorruptFrameInASequenceReachesTheConsumerAtItsFrame) {
  writeSequence("seq", 5);
  // Truncate frame 2 to half its bytes: a damaged PNG among good ones.
  const std::string bad = path("seq/2.png");
  std::vector<char> bytes;
  {
    std::ifstream in(bad, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  ASSERT_GT(bytes.size(), 20u);
  {
    std::ofstream out(bad, std::ios::binary | std::ios::trunc);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size() / 2));
  }
  io::SourceOptions o;
  o.queueCapacity = 4;  // decoded on the thread, ahead of the consumer
  auto source = io::openSource(path("seq"), o);
  auto f0 = source->next();
  auto f1 = source->next();
  ASSERT_TRUE(f0 && f1);
  EXPECT_EQ(f1->index, 1);
  const std::string msg = errorOf([&] { source->next(); }, ErrorCode::Io);
  EXPECT_TRUE(contains(msg, bad) && contains(msg, "frame 2")) << msg;
}
