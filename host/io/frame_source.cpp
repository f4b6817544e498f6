#include "strand/io/frame_source.hpp"

#include <cmath>
#include <sstream>

#include "strand/error.hpp"
#include "strand/io/image_sequence_source.hpp"
#include "strand/io/prefetch_source.hpp"
#include "strand/io/video_source.hpp"

namespace strand::io {

void validateOptions(const SourceOptions& options) {
  validateRange(options.range);
  if (!(std::isfinite(options.fps) && options.fps >= 0)) {
    std::ostringstream got;
    got << options.fps;
    throw Error(ErrorCode::InvalidArgument, "fps",
                "the frame rate must be > 0 (or 0 for the default), got " + got.str());
  }
  require(
      options.queueCapacity >= 0, ErrorCode::InvalidArgument, "queue capacity",
      "must be >= 1 (or 0 to decode on the caller's thread), got " + std::to_string(options.queueCapacity));
}

std::unique_ptr<FrameSource> openSource(const Input& input, const SourceOptions& options) {
  validateOptions(options);
  std::unique_ptr<FrameSource> source;
  switch (input.kind) {
    case InputKind::Image:
    case InputKind::Sequence:
      source = std::make_unique<ImageSequenceSource>(input.files, input.text, input.kind, options);
      break;
    case InputKind::Video:
      require(input.files.size() == 1, ErrorCode::InvalidArgument, input.text,
              "a video input names one file");
      source = VideoSource::openFile(input.files.front(), options);
      break;
    case InputKind::Camera:
      source = VideoSource::openCamera(input.camera, options);
      break;
  }
  if (options.queueCapacity > 0)
    source = std::make_unique<PrefetchSource>(std::move(source), options.queueCapacity);
  return source;
}

std::unique_ptr<FrameSource> openSource(const std::string& input, const SourceOptions& options) {
  validateOptions(options);
  return openSource(resolveInput(input), options);
}

}  // namespace strand::io
