#include "support/test_support.hpp"

#include <sys/wait.h>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "strand/device.hpp"
#include "strand/error.hpp"

namespace strand::test {

std::vector<BackendKind> availableBackends() {
  std::vector<BackendKind> kinds{BackendKind::Cpu};
  for (BackendKind k : {BackendKind::Vulkan, BackendKind::OpenCL}) {
    std::string why;
    if (!enumerateDevices(k, &why).empty()) {
      kinds.push_back(k);
    } else {
      std::printf("[ note ] %s backend absent: %s\n", toString(k), why.c_str());
    }
  }
  return kinds;
}

std::unique_ptr<Backend> makeBackend(BackendKind kind, std::string* why) {
  if (enumerateDevices(kind, why).empty()) return nullptr;
  DeviceRequest req;
  req.backend = toString(kind);
  return createBackend(req);
}

CliRun runCommand(const std::string& command, const std::filesystem::path& dir) {
  const std::string out = (dir / "stdout.txt").string(), err = (dir / "stderr.txt").string();
  CliRun r;
  const int status = std::system((command + " >" + out + " 2>" + err).c_str());
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::ifstream o(out), e(err);
  std::stringstream so, se;
  so << o.rdbuf();
  se << e.rdbuf();
  r.out = so.str();
  r.err = se.str();
  return r;
}

float maxAbs(const Image& a) {
  float m = 0.0f;
  const std::size_t n = a.pixelCount() * static_cast<std::size_t>(a.channels());
  for (std::size_t i = 0; i < n; ++i) m = std::max(m, std::fabs(a.data()[i]));
  return m;
}

float maxAbsDiff(const Image& a, const Image& b) {
  if (a.width() != b.width() || a.height() != b.height() || a.channels() != b.channels()) {
    throw Error(ErrorCode::InvalidImage, "maxAbsDiff", "image shapes differ");
  }
  float m = 0.0f;
  const std::size_t n = a.pixelCount() * static_cast<std::size_t>(a.channels());
  for (std::size_t i = 0; i < n; ++i) m = std::max(m, std::fabs(a.data()[i] - b.data()[i]));
  return m;
}

std::vector<std::string> nonEmptyLines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);)
    if (!l.empty()) out.push_back(l);
  return out;
}

void writeNoisePng(const std::filesystem::path& path) {
  cv::Mat img(96, 128, CV_8U);
  cv::randu(img, 0, 255);
  if (!cv::imwrite(path.string(), img)) throw std::runtime_error("cannot write " + path.string());
}

std::size_t filesIn(const std::filesystem::path& dir, const std::string& suffix) {
  if (!std::filesystem::is_directory(dir)) return 0;
  std::size_t n = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    if (e.is_regular_file() && name.size() >= suffix.size() &&
        name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0)
      ++n;
  }
  return n;
}

}  // namespace strand::test
