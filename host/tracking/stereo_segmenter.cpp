#include "strand/tracking/stereo_segmenter.hpp"

#include <algorithm>
#include <chrono>
#include <cstring>
#include <string>

#include "strand/error.hpp"
#include "strand/stages.hpp"

namespace strand::tracking {
namespace {

// Pipelines kept at once: each holds two frames of device images.
constexpr std::size_t kMaxPipelines = 12;

Image crop(const Image& image, const PixelWindow& w) {
  if (w.x == 0 && w.y == 0 && w.width == image.width() && w.height == image.height()) return image;
  Image out(w.width, w.height, 1);
  for (int y = 0; y < w.height; ++y)
    std::memcpy(out.row(y), image.row(w.y + y) + w.x, sizeof(float) * static_cast<std::size_t>(w.width));
  return out;
}

Image paste(Image field, const PixelWindow& w, int width, int height) {
  if (w.x == 0 && w.y == 0 && w.width == width && w.height == height) return field;
  Image out(width, height, field.channels(), 0.0f);
  const std::size_t rowFloats =
      static_cast<std::size_t>(w.width) * static_cast<std::size_t>(field.channels());
  for (int y = 0; y < w.height; ++y)
    std::memcpy(out.row(w.y + y) + static_cast<std::size_t>(w.x) * static_cast<std::size_t>(field.channels()),
                field.row(y), sizeof(float) * rowFloats);
  return out;
}

void requireInside(const PixelWindow& w, const Image& image, const char* view) {
  require(w.width > 0 && w.height > 0 && w.x >= 0 && w.y >= 0 && w.x + w.width <= image.width() &&
              w.y + w.height <= image.height(),
          ErrorCode::InvalidArgument, std::string(view) + " window",
          "must lie inside the " + std::to_string(image.width()) + "x" + std::to_string(image.height()) +
              " image, got " + std::to_string(w.width) + "x" + std::to_string(w.height) + " at (" +
              std::to_string(w.x) + ", " + std::to_string(w.y) + ")");
}

}  // namespace

StereoSegmenter::StereoSegmenter(Backend& backend, FrangiParams frangi, std::optional<BlurParams> blur)
    : backend_(backend), frangi_(std::move(frangi)), blur_(std::move(blur)) {
  frangi_.validate();
  if (blur_) blur_->validate();
}

StereoSegmenter::~StereoSegmenter() = default;

Pipeline& StereoSegmenter::pipelineFor(int width, int height) {
  const auto key = std::make_pair(width, height);
  auto it = pipelines_.find(key);
  if (it != pipelines_.end()) return *it->second;
  if (pipelines_.size() >= kMaxPipelines) pipelines_.clear();
  PipelineOptions o;
  o.framesInFlight = 2;  // the left and the right view at once
  o.warmupFrames = 0;
  o.readback = {blur_ ? "blurred_direction" : "direction"};
  auto p = std::make_unique<Pipeline>(backend_, width, height, o);
  p->add(makeFrangiStage(frangi_));
  if (blur_) p->add(makeDirectionalBlurStage(*blur_));
  return *pipelines_.emplace(key, std::move(p)).first->second;
}

StereoFields StereoSegmenter::segment(const Image& leftGrey, const Image& rightGrey) {
  const PixelWindow whole{0, 0, leftGrey.width(), leftGrey.height()};
  return segment(leftGrey, rightGrey, whole, whole);
}

StereoFields StereoSegmenter::segment(const Image& leftGrey, const Image& rightGrey,
                                      const PixelWindow& leftWindow, const PixelWindow& rightWindow) {
  const auto start = std::chrono::steady_clock::now();
  validateImage(leftGrey, 1, "left image");
  validateImage(rightGrey, 1, "right image");
  require(leftGrey.width() == rightGrey.width() && leftGrey.height() == rightGrey.height(),
          ErrorCode::InvalidImage, "stereo pair",
          "left is " + std::to_string(leftGrey.width()) + "x" + std::to_string(leftGrey.height()) +
              ", right " + std::to_string(rightGrey.width()) + "x" + std::to_string(rightGrey.height()));
  requireInside(leftWindow, leftGrey, "left");
  requireInside(rightWindow, rightGrey, "right");
  require(leftWindow.width == rightWindow.width && leftWindow.height == rightWindow.height,
          ErrorCode::InvalidArgument, "windows", "the left and right windows must have one size");
  Pipeline& p = pipelineFor(leftWindow.width, leftWindow.height);
  const std::uint64_t l = p.submit(crop(leftGrey, leftWindow));
  const std::uint64_t r = p.submit(crop(rightGrey, rightWindow));
  const std::string port = blur_ ? "blurred_direction" : "direction";
  StereoFields out;
  out.left = paste(std::move(p.wait(l).outputs.at(port)), leftWindow, leftGrey.width(), leftGrey.height());
  out.right =
      paste(std::move(p.wait(r).outputs.at(port)), rightWindow, rightGrey.width(), rightGrey.height());
  out.leftWindow = leftWindow;
  out.rightWindow = rightWindow;
  out.ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  return out;
}

}  // namespace strand::tracking
