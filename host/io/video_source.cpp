#include "strand/io/video_source.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <opencv2/videoio.hpp>
#include <opencv2/videoio/registry.hpp>
#include <system_error>

#include "strand/error.hpp"
#include "strand/io/image_header.hpp"

namespace strand::io {

namespace {

std::optional<int> expectedFrames(const cv::VideoCapture& capture, const FrameRange& range, bool live) {
  if (range.count) return range.count;
  if (live) return std::nullopt;
  const double n = capture.get(cv::CAP_PROP_FRAME_COUNT);
  if (!std::isfinite(n) || n <= range.start || n > 1e9) return std::nullopt;
  return (static_cast<int>(n) - 1 - range.start) / range.step + 1;
}

// The pixel cap from the container's (or camera's) declared frame size,
// before the first frame is decoded; a size it does not declare is checked
// on the decoded frames (next()).
void requireDeclaredSizeWithinCap(const cv::VideoCapture& capture, const std::string& name) {
  const double w = capture.get(cv::CAP_PROP_FRAME_WIDTH), h = capture.get(cv::CAP_PROP_FRAME_HEIGHT);
  if (!(std::isfinite(w) && std::isfinite(h) && w > 0 && h > 0)) return;
  const double most = 1e15;  // far over any cap; keeps the conversion defined
  requireWithinPixelCap(static_cast<std::uint64_t>(std::min(w, most)),
                        static_cast<std::uint64_t>(std::min(h, most)),
                        name + " (the container's frame size)");
}

double fallbackFps(const cv::VideoCapture& capture, const SourceOptions& options) {
  if (options.fps > 0) return options.fps;
  const double nominal = capture.get(cv::CAP_PROP_FPS);
  return std::isfinite(nominal) && nominal > 0 ? nominal : kDefaultFps;
}

// The rate the source was recorded at: the container's when it has one.
double sourceFps(const cv::VideoCapture& capture, const SourceOptions& options) {
  const double nominal = capture.get(cv::CAP_PROP_FPS);
  if (std::isfinite(nominal) && nominal > 0) return nominal;
  return options.fps > 0 ? options.fps : kDefaultFps;
}

}  // namespace

VideoSource::VideoSource(Opened, std::unique_ptr<cv::VideoCapture> capture, SourceInfo info,
                         const SourceOptions& options, double fps)
    : FrameSource(std::move(info)),
      capture_(std::move(capture)),
      range_(options.range),
      fps_(fps),
      live_(this->info().kind == InputKind::Camera) {}

VideoSource::~VideoSource() = default;

std::unique_ptr<VideoSource> VideoSource::openFile(const std::string& path, const SourceOptions& options) {
  validateOptions(options);
  std::error_code ec;
  require(path.find("://") != std::string::npos || std::filesystem::exists(path, ec), ErrorCode::Io, path,
          "no such file");
  auto capture = std::make_unique<cv::VideoCapture>();
  const bool ffmpeg = cv::videoio_registry::hasBackend(cv::CAP_FFMPEG);
  bool opened = false;
  try {
    opened = capture->open(path, ffmpeg ? cv::CAP_FFMPEG : cv::CAP_ANY);
  } catch (const cv::Exception& e) {
    throw Error(ErrorCode::Io, path, std::string("cannot open video: ") + e.what());
  }
  require(opened && capture->isOpened(), ErrorCode::Io, path,
          std::string("cannot open video (OpenCV's ") + (ffmpeg ? "FFmpeg backend" : "video backends") +
              " cannot read it: not a video, an unsupported codec, or a damaged file)");
  requireDeclaredSizeWithinCap(*capture, path);
  SourceInfo info{path, InputKind::Video, expectedFrames(*capture, options.range, false),
                  sourceFps(*capture, options)};
  const double fps = fallbackFps(*capture, options);
  return std::make_unique<VideoSource>(Opened{}, std::move(capture), std::move(info), options, fps);
}

std::unique_ptr<VideoSource> VideoSource::openCamera(int index, const SourceOptions& options) {
  validateOptions(options);
  const std::string name = "camera " + std::to_string(index);
  require(index >= 0, ErrorCode::InvalidArgument, name, "the camera number must be >= 0");
  auto capture = std::make_unique<cv::VideoCapture>();
  bool opened = false;
  try {
    opened = capture->open(index, cv::CAP_ANY);
  } catch (const cv::Exception& e) {
    throw Error(ErrorCode::Io, name, "cannot open camera " + std::to_string(index) + ": " + e.what());
  }
  require(opened && capture->isOpened(), ErrorCode::Io, name,
          "cannot open camera " + std::to_string(index) + " (no such device, or it is busy or not readable)");
  requireDeclaredSizeWithinCap(*capture, name);
  SourceInfo info{name, InputKind::Camera, expectedFrames(*capture, options.range, true),
                  sourceFps(*capture, options)};
  const double fps = fallbackFps(*capture, options);
  return std::make_unique<VideoSource>(Opened{}, std::move(capture), std::move(info), options, fps);
}

std::optional<Frame> VideoSource::ended(int at) {
  const std::string& name = info().name;
  if (live_)
    throw Error(ErrorCode::Io, name, "the camera stopped delivering frames at frame " + std::to_string(at));
  if (delivered_ == 0 && at == 0)
    throw Error(ErrorCode::Io, name, "the video has no frames (or its first frame cannot be decoded)");
  if (delivered_ == 0)
    throw Error(ErrorCode::Io, name,
                "the range (" + range_.describe() + ") starts at frame " + std::to_string(range_.start) +
                    " but the video ends at frame " + std::to_string(at - 1) + " (" + std::to_string(at) +
                    " frames)");
  if (range_.count)
    throw Error(ErrorCode::Io, name,
                "the video ended after frame " + std::to_string(at - 1) + ", before frame " +
                    std::to_string(range_.indexOf(delivered_)) + " of the range (" + range_.describe() +
                    "; " + std::to_string(delivered_) + " of " + std::to_string(*range_.count) +
                    " frames delivered)");
  return std::nullopt;
}

std::optional<Frame> VideoSource::next() {
  if (finished_ || (range_.count && delivered_ == *range_.count)) {
    finished_ = true;
    return std::nullopt;
  }
  finished_ = true;  // until this frame is delivered: after an error or the end the source stays finished
  const int target = delivered_ == 0 ? range_.start : position_ + range_.step - 1;
  Frame frame;
  try {
    for (; position_ < target; ++position_)
      if (!capture_->grab()) return ended(position_);
    // A new matrix per frame: frames in flight must not share pixels.
    if (!capture_->read(frame.image)) return ended(position_);
  } catch (const cv::Exception& e) {
    throw Error(ErrorCode::Io, info().name,
                "cannot decode frame " + std::to_string(position_) + ": " + e.what());
  }
  frame.index = position_++;
  requireWithinPixelCap(static_cast<std::uint64_t>(frame.image.cols),
                        static_cast<std::uint64_t>(frame.image.rows),
                        info().name + " (" + frame.describe() + ")");
  const double ms = capture_->get(cv::CAP_PROP_POS_MSEC);
  frame.timestampMs = std::isfinite(ms) && ms > 0 ? ms : frame.index * 1000.0 / fps_;
  validateFrameMat(frame.image, info().name + " (" + frame.describe() + ")");
  shape_.check(frame, info().name);
  ++delivered_;
  finished_ = false;
  return frame;
}

}  // namespace strand::io
