#include "strand/io/picture_sink.hpp"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "strand/error.hpp"
#include "strand/io/atomic_file.hpp"
#include "strand/io/image_io.hpp"
#include "strand/io/output_folder.hpp"

namespace strand::io {
namespace {

std::string lowerExtension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

class VideoSink : public PictureSink {
 public:
  // The video goes to a temporary next to the target (atomic_file.hpp) and
  // replaces it at close(); an error before that leaves the old file.
  VideoSink(std::string path, double fps, std::string option)
      : path_(std::move(path)), fps_(fps), option_(std::move(option)), file_(path_) {}
  ~VideoSink() override { writer_.release(); }

  void write(const cv::Mat& bgr, int index) override {
    if (!writer_.isOpened()) {
      // mp4v is the codec every FFmpeg build writes into .mp4; MJPG the one
      // OpenCV writes into .avi and .mkv even without FFmpeg.
      const int fourcc = lowerExtension(path_) == ".mp4" ? cv::VideoWriter::fourcc('m', 'p', '4', 'v')
                                                         : cv::VideoWriter::fourcc('M', 'J', 'P', 'G');
      size_ = bgr.size();
      writer_.open(file_.tempPath(), fourcc, fps_, size_, true);
      require(writer_.isOpened(), ErrorCode::Io, option_, "cannot open the video " + path_ + " for writing");
    }
    require(bgr.size() == size_, ErrorCode::Io, option_,
            "frame " + std::to_string(index) + " differs in size from the first frame of " + path_);
    writer_.write(bgr);
    ++frames_;
  }
  void close() override {
    if (closed_) return;
    closed_ = true;
    writer_.release();
    // VideoWriter reports no write error; an empty file after frames is one.
    std::error_code ec;
    require(frames_ == 0 || std::filesystem::file_size(file_.tempPath(), ec) > 0, ErrorCode::Io, option_,
            "writing the video " + path_ + " failed (disk full?)");
    try {
      file_.commit();
    } catch (const Error& e) {
      throw Error(ErrorCode::Io, option_, e.what());
    }
  }

 private:
  std::string path_;
  double fps_;
  std::string option_;
  AtomicFile file_;
  cv::VideoWriter writer_;
  cv::Size size_;
  int frames_ = 0;
  bool closed_ = false;
};

class FolderSink : public PictureSink {
 public:
  FolderSink(std::string folder, std::string what, std::string option)
      : folder_(std::move(folder)), what_(std::move(what)), option_(std::move(option)) {}

  void write(const cv::Mat& bgr, int index) override {
    const std::string file = (std::filesystem::path(folder_) / frameFileName(index, what_, ".png")).string();
    try {
      writePicture(file, bgr);  // checked to the last byte
    } catch (const Error& e) {
      throw Error(ErrorCode::Io, option_, e.what());
    }
  }

 private:
  std::string folder_, what_, option_;
};

}  // namespace

bool isVideoPath(const std::string& path) {
  const std::string ext = lowerExtension(path);
  return ext == ".avi" || ext == ".mp4" || ext == ".mkv";
}

std::unique_ptr<PictureSink> openPictureSink(const std::string& path, double fps, const std::string& what,
                                             const std::string& option) {
  namespace fs = std::filesystem;
  if (isVideoPath(path)) {
    const fs::path parent = fs::path(path).parent_path();
    std::error_code ec;
    require(parent.empty() || fs::is_directory(parent, ec), ErrorCode::Io, option,
            "cannot write " + path + ": no such folder " + parent.string());
    require(!fs::is_directory(path, ec), ErrorCode::Io, option, path + " is a folder; expected a video file");
    return std::make_unique<VideoSink>(path, fps > 0 ? fps : 30.0, option);
  }
  ensureOutputFolder(path, option);
  return std::make_unique<FolderSink>(path, what, option);
}

}  // namespace strand::io
