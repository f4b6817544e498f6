#include "strand/io/library_messages.hpp"

#include <unistd.h>

#include <cstdio>
#include <iostream>
#include <mutex>
#include <opencv2/imgcodecs.hpp>
#include <set>
#include <sstream>

#include "strand/error.hpp"

namespace strand::io {

namespace {

std::mutex& captureMutex() {
  static std::mutex m;
  return m;
}

// fd 2 pointed at a temporary file for the lifetime of the object.
class StderrRedirect {
 public:
  StderrRedirect() {
    std::cerr.flush();
    std::fflush(stderr);
    file_ = std::tmpfile();
    if (!file_) return;  // no temporary: nothing is captured, nothing breaks
    saved_ = ::dup(2);
    if (saved_ < 0 || ::dup2(::fileno(file_), 2) < 0) {
      if (saved_ >= 0) ::close(saved_);
      saved_ = -1;
    }
  }
  StderrRedirect(const StderrRedirect&) = delete;
  StderrRedirect& operator=(const StderrRedirect&) = delete;
  ~StderrRedirect() {
    restore();
    if (file_) std::fclose(file_);
  }
  // Restores fd 2 and returns what was written meanwhile.
  std::string finish() {
    restore();
    std::string text;
    if (!file_) return text;
    std::rewind(file_);
    char buf[4096];
    for (std::size_t n; (n = std::fread(buf, 1, sizeof buf, file_)) > 0;) text.append(buf, n);
    return text;
  }

 private:
  void restore() {
    if (saved_ < 0) return;
    std::cerr.flush();
    std::fflush(stderr);
    ::dup2(saved_, 2);
    ::close(saved_);
    saved_ = -1;
  }
  std::FILE* file_ = nullptr;
  int saved_ = -1;
};

std::string trim(const std::string& s) {
  const auto a = s.find_first_not_of(" \t\r");
  if (a == std::string::npos) return "";
  return s.substr(a, s.find_last_not_of(" \t\r") - a + 1);
}

// "imread_('x.pgm'): can't read data: OpenCV(4.6.0) ./modules/...cpp:110:
// error: (-2:Unspecified error) Unexpected end of input stream in function
// 'readBlock'" -> "can't read data: Unexpected end of input stream".
std::string simplify(std::string line) {
  if (line.rfind("imread_(", 0) == 0) {
    const auto colon = line.find("): ");
    if (colon != std::string::npos) line = line.substr(colon + 3);
  }
  const auto cv = line.find("OpenCV(");
  if (cv != std::string::npos) {
    std::string head = line.substr(0, cv), detail = line.substr(cv);
    const auto err = detail.find(" error: (");
    if (err != std::string::npos) {
      const auto close = detail.find(") ", err);
      detail = close == std::string::npos ? "" : detail.substr(close + 2);
      const auto fn = detail.find(" in function ");
      if (fn != std::string::npos) detail = detail.substr(0, fn);
    }
    line = trim(head) + (head.empty() || detail.empty() ? "" : " ") + detail;
  }
  return trim(line);
}

}  // namespace

std::string captureStderr(const std::function<void()>& work, std::string* captured) {
  const std::lock_guard<std::mutex> lock(captureMutex());
  StderrRedirect redirect;
  try {
    work();
  } catch (...) {
    const std::string text = redirect.finish();
    if (captured) *captured = text;
    throw;
  }
  return redirect.finish();
}

std::string foldLibraryMessages(const std::string& text) {
  constexpr std::size_t kMaxLength = 300;
  std::istringstream in(text);
  std::set<std::string> seen;
  std::string out;
  for (std::string line; std::getline(in, line);) {
    line = simplify(trim(line));
    if (line.empty() || !seen.insert(line).second) continue;
    if (!out.empty()) out += "; ";
    out += line;
  }
  if (out.size() > kMaxLength) out = out.substr(0, kMaxLength) + "...";
  return out;
}

cv::Mat decodeImageFile(const std::string& path, int flags, const std::string& what) {
  cv::Mat image;
  std::string said;
  std::string cvError;
  try {
    said = captureStderr([&] { image = cv::imread(path, flags); }, &said);
  } catch (const cv::Exception& e) {
    cvError = e.err;
  }
  const std::string where = what.empty() ? "" : " (" + what + ")";
  const std::string folded = foldLibraryMessages(said);
  if (!cvError.empty())
    throw Error(ErrorCode::Io, path,
                "cannot decode image" + where + ": " + cvError + (folded.empty() ? "" : "; " + folded));
  if (image.empty())
    throw Error(ErrorCode::Io, path,
                "cannot read image" + where + " (unknown format or corrupt file" +
                    (folded.empty() ? "" : ": " + folded) + ")");
  if (!said.empty()) std::fputs(said.c_str(), stderr);
  return image;
}

}  // namespace strand::io
