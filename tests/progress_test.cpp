// cli::Progress without a terminal or real time: a fake clock and a
// temporary stream, so the tests do not depend on timing.
#include <gtest/gtest.h>

#include <cstdio>
#include <memory>
#include <string>

#include "strand/cli/progress.hpp"

using strand::cli::Progress;

namespace {

// The text written to a tmpfile.
std::string contents(std::FILE* f) {
  std::fflush(f);
  std::rewind(f);
  std::string text;
  for (int c; (c = std::fgetc(f)) != EOF;) text.push_back(static_cast<char>(c));
  return text;
}

struct FileCloser {
  void operator()(std::FILE* f) const { std::fclose(f); }
};
using File = std::unique_ptr<std::FILE, FileCloser>;

}  // namespace

TEST(Progress, LineFormatHasCountFpsAndEta) {
  double now = 0;
  const Progress p(stderr, Progress::Mode::Lines, "frangi", 100, [&] { return now; });
  EXPECT_EQ(p.line(0, 0), "frangi: frame 0/100");
  EXPECT_EQ(p.line(25, 2.0), "frangi: frame 25/100, 12.5 fps, ETA 0:06");
  const Progress open(
      stderr, Progress::Mode::Lines, "flow", std::nullopt, [&] { return now; }, 1.0, "pair");
  EXPECT_EQ(open.line(3, 1.0), "flow: pair 3, 3.0 fps");
}

TEST(Progress, PlainLinesAtMostEveryIntervalAndAlwaysTheLast) {
  File f(std::tmpfile());
  ASSERT_TRUE(f);
  double now = 0;
  Progress p(
      f.get(), Progress::Mode::Lines, "frangi", 5, [&] { return now; }, 1.0);
  for (int done = 1; done <= 5; ++done) {
    now += 0.4;  // a line at 1.2 s (frame 3) only; then the last at finish
    p.update(done);
  }
  p.finish(5);
  EXPECT_EQ(contents(f.get()),
            "frangi: frame 3/5, 2.5 fps, ETA 0:01\nfrangi: frame 5/5, 2.5 fps, ETA 0:00\n");
}

TEST(Progress, TerminalRedrawsInPlace) {
  File f(std::tmpfile());
  ASSERT_TRUE(f);
  double now = 0;
  Progress p(
      f.get(), Progress::Mode::Terminal, "frangi", 2, [&] { return now; }, 1.0);
  now = 1;
  p.update(1);
  now = 2;
  p.update(2);
  p.finish(2);
  EXPECT_EQ(contents(f.get()),
            "\rfrangi: frame 1/2, 1.0 fps, ETA 0:01\033[K\rfrangi: frame 2/2, 1.0 fps, ETA 0:00\033[K\n");
}

TEST(Progress, QuietPrintsNothing) {
  File f(std::tmpfile());
  ASSERT_TRUE(f);
  double now = 0;
  Progress p(f.get(), Progress::Mode::Quiet, "frangi", 2, [&] { return now; });
  now = 5;
  p.update(1);
  p.finish(2);
  EXPECT_EQ(contents(f.get()), "");
}
