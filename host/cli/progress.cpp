#include "strand/cli/progress.hpp"

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <utility>

namespace strand::cli {

Progress::Progress(std::FILE* out, Mode mode, std::string label, std::optional<int> total, Clock clock,
                   double intervalSeconds, std::string unit)
    : out_(out),
      mode_(mode),
      label_(std::move(label)),
      unit_(std::move(unit)),
      total_(total),
      clock_(std::move(clock)),
      interval_(intervalSeconds),
      start_(clock_()),
      lastPrint_(start_) {}

Progress::Mode Progress::modeForStderr(bool quiet) {
  if (quiet) return Mode::Quiet;
  return ::isatty(STDERR_FILENO) ? Mode::Terminal : Mode::Lines;
}

Progress::Clock Progress::steadyClock() {
  return [] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
  };
}

std::string Progress::line(int done, double elapsedSeconds) const {
  std::string text = label_ + ": " + unit_ + " " + std::to_string(done);
  if (total_) text += "/" + std::to_string(*total_);
  if (elapsedSeconds <= 0 || done <= 0) return text;
  const double fps = done / elapsedSeconds;
  char buf[64];
  std::snprintf(buf, sizeof buf, ", %.1f fps", fps);
  text += buf;
  if (total_ && *total_ >= done) {
    const long eta = std::lround((*total_ - done) / fps);
    std::snprintf(buf, sizeof buf, ", ETA %ld:%02ld", eta / 60, eta % 60);
    text += buf;
  }
  return text;
}

void Progress::update(int done) {
  if (mode_ == Mode::Quiet) return;
  const double now = clock_();
  // A terminal redraws a few times a second; a log gets a line per interval.
  const double every = mode_ == Mode::Terminal ? interval_ / 4 : interval_;
  if (now - lastPrint_ < every) return;
  lastPrint_ = now;
  print(line(done, now - start_));
  printedDone_ = done;
}

void Progress::finish(int done) {
  if (mode_ == Mode::Quiet) return;
  // The last frame is always reported, however short the run.
  if (printedDone_ != done) {
    print(line(done, clock_() - start_));
    printedDone_ = done;
  }
  if (mode_ == Mode::Terminal) std::fputc('\n', out_);
  std::fflush(out_);
}

void Progress::print(const std::string& text) {
  if (mode_ == Mode::Terminal) {
    // \033[K clears what a longer earlier line left behind.
    std::fprintf(out_, "\r%s\033[K", text.c_str());
  } else {
    std::fprintf(out_, "%s\n", text.c_str());
  }
  std::fflush(out_);
}

}  // namespace strand::cli
