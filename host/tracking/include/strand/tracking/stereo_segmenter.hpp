// The segmentation step of the stereo thread tracker: Frangi (and the
// optional directional blur) of a left and a right grey image through the
// engine's Pipeline on the caller's backend, both views in flight at once,
// on the whole frame or on a window of it (the region of interest around
// the predicted thread). The result is a pair of full-size direction fields
// V' (2 channels), zero outside the window, as thread_iteration.hpp takes.
#pragma once

#include <map>
#include <memory>
#include <optional>
#include <utility>

#include "strand/backend.hpp"
#include "strand/directional_blur.hpp"
#include "strand/frangi.hpp"
#include "strand/image.hpp"
#include "strand/pipeline.hpp"

namespace strand::tracking {

// A pixel rectangle [x, x + width) x [y, y + height).
struct PixelWindow {
  int x = 0, y = 0, width = 0, height = 0;
  bool operator==(const PixelWindow&) const = default;
};

struct StereoFields {
  Image left, right;  // V' (2 ch), the size of the input images
  // Where each view was segmented (the same size in both; the whole image
  // without a window).
  PixelWindow leftWindow, rightWindow;
  double ms = 0.0;  // wall time of the segmentation of both views
};

class StereoSegmenter {
 public:
  StereoSegmenter(Backend& backend, FrangiParams frangi, std::optional<BlurParams> blur);
  StereoSegmenter(const StereoSegmenter&) = delete;
  StereoSegmenter& operator=(const StereoSegmenter&) = delete;
  ~StereoSegmenter();

  // Both views (1-channel grey images of one size) on the whole image.
  StereoFields segment(const Image& leftGrey, const Image& rightGrey);
  // Only the windows (of one size, inside the images), the rest zero.
  StereoFields segment(const Image& leftGrey, const Image& rightGrey, const PixelWindow& leftWindow,
                       const PixelWindow& rightWindow);

  const FrangiParams& frangi() const { return frangi_; }

 private:
  Pipeline& pipelineFor(int width, int height);

  Backend& backend_;
  FrangiParams frangi_;
  std::optional<BlurParams> blur_;
  // One pipeline per window size (sizes are rounded by the tracker, so few
  // exist); cleared when it holds too many.
  std::map<std::pair<int, int>, std::unique_ptr<Pipeline>> pipelines_;
};

}  // namespace strand::tracking
