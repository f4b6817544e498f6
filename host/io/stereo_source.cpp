#include "strand/io/stereo_source.hpp"

#include <tuple>

#include "strand/error.hpp"

namespace strand::io {

namespace {

Image greyOf(const cv::Mat& view, int index, const char* side, const GreyOptions& options) {
  try {
    return toGrey(view, options);
  } catch (const Error& e) {
    throw Error(e.code(), std::string(side) + " view of frame " + std::to_string(index), e.what());
  }
}

class PairedSource final : public StereoSource {
 public:
  PairedSource(std::unique_ptr<FrameSource> left, std::unique_ptr<FrameSource> right)
      : StereoSource(left->info().name + " + " + right->info().name),
        left_(std::move(left)),
        right_(std::move(right)) {}

  std::optional<StereoFrame> next() override {
    std::optional<Frame> l = left_->next();
    std::optional<Frame> r = right_->next();
    if (!l && !r) return std::nullopt;
    if (!l || !r) {
      const FrameSource& ended = l ? *right_ : *left_;
      const Frame& more = l ? *l : *r;
      throw Error(ErrorCode::Io, name(),
                  std::string("the ") + (l ? "right" : "left") + " stream " + ended.info().name +
                      " ended before frame " + std::to_string(more.index) + ", which the " +
                      (l ? "left" : "right") + " stream has (the two streams must have the same length)");
    }
    require(l->index == r->index, ErrorCode::InvalidArgument, name(),
            "the left frame " + std::to_string(l->index) + " pairs with the right frame " +
                std::to_string(r->index) + " (open both streams with the same range)");
    require(l->image.size() == r->image.size() && l->image.type() == r->image.type(), ErrorCode::InvalidImage,
            name(),
            "frame " + std::to_string(l->index) + ": the left frame is " + describeMat(l->image) +
                " but the right frame is " + describeMat(r->image) +
                " (both views must have the same size and type)");
    return StereoFrame{l->index, l->timestampMs, std::move(l->image), std::move(r->image)};
  }

 private:
  std::unique_ptr<FrameSource> left_;
  std::unique_ptr<FrameSource> right_;
};

class SplitSource final : public StereoSource {
 public:
  SplitSource(std::unique_ptr<FrameSource> source, StereoLayout layout)
      : StereoSource(source->info().name + " (" + toString(layout) + ")"),
        source_(std::move(source)),
        layout_(layout) {}
  SplitSource(std::unique_ptr<FrameSource> source, RectsForSize rects)
      : StereoSource(source->info().name + " (catadioptric)"),
        source_(std::move(source)),
        rectsForSize_(std::move(rects)) {}

  std::optional<StereoFrame> next() override {
    std::optional<Frame> f = source_->next();
    if (!f) return std::nullopt;
    StereoFrame pair{f->index, f->timestampMs, {}, {}};
    try {
      if (rectsForSize_) {
        if (!rects_) rects_ = rectsForSize_(f->image.size());
        std::tie(pair.left, pair.right) = splitFrame(f->image, *rects_);
      } else {
        std::tie(pair.left, pair.right) = splitFrame(f->image, layout_);
      }
    } catch (const Error& e) {
      throw Error(e.code(), name(), f->describe() + ": " + e.what());
    }
    return pair;
  }

 private:
  std::unique_ptr<FrameSource> source_;
  StereoLayout layout_ = StereoLayout::SideBySide;
  RectsForSize rectsForSize_;
  std::optional<CatadioptricRects> rects_;
};

void requireSource(const std::unique_ptr<FrameSource>& source, const char* which) {
  require(source != nullptr, ErrorCode::InvalidArgument, "stereo source",
          std::string("the ") + which + " source is null");
}

}  // namespace

Image StereoFrame::leftGrey(const GreyOptions& options) const {
  return greyOf(left, index, "left", options);
}

Image StereoFrame::rightGrey(const GreyOptions& options) const {
  return greyOf(right, index, "right", options);
}

std::unique_ptr<StereoSource> pairStreams(std::unique_ptr<FrameSource> left,
                                          std::unique_ptr<FrameSource> right) {
  requireSource(left, "left");
  requireSource(right, "right");
  return std::make_unique<PairedSource>(std::move(left), std::move(right));
}

std::unique_ptr<StereoSource> splitStream(std::unique_ptr<FrameSource> source, StereoLayout layout) {
  requireSource(source, "stereo");
  return std::make_unique<SplitSource>(std::move(source), layout);
}

std::unique_ptr<StereoSource> splitStream(std::unique_ptr<FrameSource> source,
                                          const CatadioptricRects& rects) {
  return splitStream(std::move(source), RectsForSize([rects](cv::Size) { return rects; }));
}

std::unique_ptr<StereoSource> splitStream(std::unique_ptr<FrameSource> source, RectsForSize rects) {
  requireSource(source, "catadioptric");
  require(static_cast<bool>(rects), ErrorCode::InvalidArgument, "catadioptric rects", "no rectangles given");
  return std::make_unique<SplitSource>(std::move(source), std::move(rects));
}

std::unique_ptr<StereoSource> openStereo(const std::string& left, const std::string& right,
                                         const SourceOptions& options) {
  return pairStreams(openSource(left, options), openSource(right, options));
}

std::unique_ptr<StereoSource> openStereo(const std::string& input, StereoLayout layout,
                                         const SourceOptions& options) {
  return splitStream(openSource(input, options), layout);
}

std::unique_ptr<StereoSource> openStereo(const std::string& input, const CatadioptricRects& rects,
                                         const SourceOptions& options) {
  return splitStream(openSource(input, options), rects);
}

}  // namespace strand::io
