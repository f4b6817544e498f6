#include "strand/io/prefetch_source.hpp"

#include "strand/error.hpp"

namespace strand::io {

namespace {

const SourceInfo& checkedInfo(const std::unique_ptr<FrameSource>& source, int capacity) {
  require(source != nullptr, ErrorCode::InvalidArgument, "PrefetchSource", "the source is null");
  require(capacity >= 1, ErrorCode::InvalidArgument, "queue capacity",
          "must be >= 1, got " + std::to_string(capacity));
  return source->info();
}

}  // namespace

PrefetchSource::PrefetchSource(std::unique_ptr<FrameSource> source, int capacity)
    : FrameSource(checkedInfo(source, capacity)),
      source_(std::move(source)),
      queue_(static_cast<std::size_t>(capacity)),
      thread_([this](std::stop_token stop) { decode(stop); }) {}

// The jthread member requests stop and joins; nothing else to do.
PrefetchSource::~PrefetchSource() = default;

void PrefetchSource::decode(std::stop_token stop) {
  while (!stop.stop_requested()) {
    Item item;
    try {
      std::optional<Frame> frame = source_->next();
      if (frame)
        item = std::move(*frame);
      else
        item = End{};
    } catch (...) {
      item = std::current_exception();
    }
    const bool last = !std::holds_alternative<Frame>(item);
    if (!queue_.push(std::move(item), stop) || last) return;
  }
}

std::optional<Frame> PrefetchSource::next() {
  if (error_) std::rethrow_exception(error_);
  if (finished_) return std::nullopt;
  Item item = queue_.pop();
  if (auto* frame = std::get_if<Frame>(&item)) return std::move(*frame);
  if (auto* error = std::get_if<std::exception_ptr>(&item)) {
    error_ = *error;
    std::rethrow_exception(error_);
  }
  finished_ = true;
  return std::nullopt;
}

}  // namespace strand::io
