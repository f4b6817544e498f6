// Progress of a long run on stderr: "frame n/N, fps, ETA". On a terminal one
// line is redrawn in place (\r); otherwise (a log file, a pipe, a test) a
// plain line is printed at most every interval and always for the last
// frame, so a log shows the run without a flood of lines. Quiet prints
// nothing. The stream and the clock are injected so that tests need neither
// a terminal nor real time.
#pragma once

#include <cstdio>
#include <functional>
#include <optional>
#include <string>

namespace strand::cli {

class Progress {
 public:
  enum class Mode { Quiet, Terminal, Lines };
  // Seconds since an arbitrary origin.
  using Clock = std::function<double()>;

  // label: what runs ("frangi"); total: the frames expected, when known;
  // unit: what is counted ("frame", "pair").
  Progress(std::FILE* out, Mode mode, std::string label, std::optional<int> total, Clock clock,
           double intervalSeconds = 1.0, std::string unit = "frame");
  // The mode for stderr: Quiet when asked, Terminal when stderr is a tty.
  static Mode modeForStderr(bool quiet);
  // A steady clock in seconds.
  static Clock steadyClock();

  // done frames are finished. Prints when the mode and the interval say so.
  void update(int done);
  // The run ended after done frames: the last line (on a terminal, ends it).
  void finish(int done);

  // "frangi: frame 3/5, 12.5 fps, ETA 0:02": the line the reporter prints.
  std::string line(int done, double elapsedSeconds) const;

 private:
  std::FILE* out_;
  Mode mode_;
  std::string label_, unit_;
  std::optional<int> total_;
  Clock clock_;
  double interval_;
  double start_;
  double lastPrint_;
  int printedDone_ = -1;  // the frame count last printed; -1: nothing yet

  void print(const std::string& text);
};

}  // namespace strand::cli
