#include "strand/io/image_sequence_source.hpp"

#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <system_error>

#include "strand/error.hpp"
#include "strand/io/checked_file.hpp"
#include "strand/io/library_messages.hpp"

namespace strand::io {

namespace {

SourceInfo sequenceInfo(const std::vector<std::string>& files, std::string name, InputKind kind,
                        const SourceOptions& options) {
  validateOptions(options);
  const FrameRange& range = options.range;
  const int n = static_cast<int>(files.size());
  require(n > 0, ErrorCode::Io, name, "no image files");
  require(range.start < n, ErrorCode::Io, name,
          "the range starts at frame " + std::to_string(range.start) + " but the " + toString(kind) +
              " has " + std::to_string(n) + " frame" + (n == 1 ? "" : "s") + " (0.." + std::to_string(n - 1) +
              ")");
  if (range.count)
    require(range.lastIndex() < n, ErrorCode::Io, name,
            "the range (" + range.describe() + ") needs frame " + std::to_string(range.lastIndex()) +
                " but the " + toString(kind) + " ends at frame " + std::to_string(n - 1) + " (" +
                std::to_string(n) + " files)");
  const int available = (n - 1 - range.start) / range.step + 1;
  return SourceInfo{std::move(name), kind, range.count ? *range.count : available,
                    options.fps > 0 ? options.fps : kDefaultFps};
}

}  // namespace

ImageSequenceSource::ImageSequenceSource(std::vector<std::string> files, std::string name, InputKind kind,
                                         const SourceOptions& options)
    : FrameSource(sequenceInfo(files, std::move(name), kind, options)),
      files_(std::move(files)),
      range_(options.range),
      fps_(options.fps > 0 ? options.fps : kDefaultFps) {}

std::optional<Frame> ImageSequenceSource::next() {
  if (finished_ || delivered_ == *info().frames) {
    finished_ = true;
    return std::nullopt;
  }
  finished_ = true;  // until this frame is delivered: after an error the source stays finished
  Frame frame;
  frame.index = range_.indexOf(delivered_);
  frame.path = files_[static_cast<std::size_t>(frame.index)];
  frame.timestampMs = frame.index * 1000.0 / fps_;
  const std::string which = "frame " + std::to_string(frame.index) + " of " + info().name;
  std::error_code ec;
  require(std::filesystem::exists(frame.path, ec), ErrorCode::Io, frame.path, "no such file (" + which + ")");
  checkImageFile(frame.path);
  frame.image = decodeImageFile(frame.path, cv::IMREAD_UNCHANGED, which);
  validateFrameMat(frame.image, frame.path + " (" + which + ")");
  shape_.check(frame, info().name);
  ++delivered_;
  finished_ = false;
  return frame;
}

}  // namespace strand::io
