#include "frame_stream.hpp"

#include <algorithm>
#include <string>

#include "strand/device.hpp"
#include "strand/error.hpp"

GST_DEBUG_CATEGORY_EXTERN(strand_gst_debug);
#define GST_CAT_DEFAULT strand_gst_debug

namespace strand::gst {
namespace {

constexpr std::size_t kRecent = 101;

void stamp(GstBuffer* out, const PendingFrame& f) {
  GST_BUFFER_PTS(out) = f.pts;
  GST_BUFFER_DTS(out) = f.dts;
  GST_BUFFER_DURATION(out) = f.duration;
  GST_BUFFER_OFFSET(out) = f.offset;
  GST_BUFFER_OFFSET_END(out) = f.offsetEnd;
  if (f.discont) GST_BUFFER_FLAG_SET(out, GST_BUFFER_FLAG_DISCONT);
}

}  // namespace

void postEngineError(GstElement* element, const std::exception& e) {
  const auto* err = dynamic_cast<const Error*>(&e);
  if (err && err->code() == ErrorCode::BackendUnavailable) {
    GST_ELEMENT_ERROR(element, RESOURCE, NOT_FOUND, ("%s", e.what()),
                      ("strand error: %s", toString(err->code())));
  } else if (err && err->code() == ErrorCode::InvalidArgument) {
    GST_ELEMENT_ERROR(element, LIBRARY, SETTINGS, ("%s", e.what()),
                      ("strand error: %s", toString(err->code())));
  } else {
    GST_ELEMENT_ERROR(element, LIBRARY, FAILED, ("%s", e.what()),
                      ("strand error: %s", err ? toString(err->code()) : "exception"));
  }
}

GstClockTime frameDurationOf(const GstVideoInfo& info) {
  if (GST_VIDEO_INFO_FPS_N(&info) <= 0 || GST_VIDEO_INFO_FPS_D(&info) <= 0) return GST_CLOCK_TIME_NONE;
  return gst_util_uint64_scale_int(GST_SECOND, GST_VIDEO_INFO_FPS_D(&info), GST_VIDEO_INFO_FPS_N(&info));
}

Backend& FrameStream::backend(BackendKind kind, int device) {
  if (!backend_ || kind != backendKind_ || device != deviceIndex_) {
    discard();
    pipeline_.reset();
    backend_.reset();
    DeviceRequest request;
    request.backend = toString(kind);
    request.device = "#" + std::to_string(device);
    backend_ = createBackend(request);
    backendKind_ = kind;
    deviceIndex_ = device;
    GST_INFO_OBJECT(element_, "opened %s device #%d: %s", toString(kind), device,
                    backend_->info().name.c_str());
  }
  return *backend_;
}

void FrameStream::start(std::unique_ptr<Pipeline> pipeline, int depth, GstClockTime frameDuration,
                        Render render) {
  discard();
  failedCaps_.reset();
  pipeline_ = std::move(pipeline);
  render_ = std::move(render);
  const GstClockTime added =
      GST_CLOCK_TIME_IS_VALID(frameDuration) ? static_cast<GstClockTime>(depth - 1) * frameDuration : 0;
  bool changed = false;
  {
    std::lock_guard lock(mutex_);
    depth_ = static_cast<std::size_t>(depth);
    changed = added != addedLatency_;
    addedLatency_ = added;
  }
  if (changed) gst_element_post_message(GST_ELEMENT(element_), gst_message_new_latency(GST_OBJECT(element_)));
}

void FrameStream::rememberFailedCaps(GstCaps* caps) {
  failedCaps_.reset(gst_caps_ref(caps));
}

bool FrameStream::failedBefore(GstCaps* caps) const {
  return failedCaps_ && gst_caps_is_equal(failedCaps_.get(), caps);
}

void FrameStream::add(std::uint64_t id, GstBuffer* input, bool keepInput,
                      std::chrono::steady_clock::time_point arrived) {
  PendingFrame f;
  f.id = id;
  f.pts = GST_BUFFER_PTS(input);
  f.dts = GST_BUFFER_DTS(input);
  f.duration = GST_BUFFER_DURATION(input);
  f.offset = GST_BUFFER_OFFSET(input);
  f.offsetEnd = GST_BUFFER_OFFSET_END(input);
  f.discont = GST_BUFFER_IS_DISCONT(input);
  if (keepInput) f.input.reset(gst_buffer_ref(input));
  f.arrived = arrived;
  pending_.push_back(std::move(f));
}

GstFlowReturn FrameStream::produce(GstBuffer** out) {
  PendingFrame f = std::move(pending_.front());
  pending_.pop_front();
  GstBuffer* buffer = nullptr;
  const bool ok = guarded(GST_ELEMENT(element_), [&] {
    FrameResult r = pipeline_->wait(f.id);
    buffer = render_(f, r);
  });
  if (!ok) return GST_FLOW_ERROR;
  stamp(buffer, f);
  const double ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - f.arrived).count();
  {
    std::lock_guard lock(mutex_);
    lastMs_ = ms;
    if (recentMs_.size() < kRecent)
      recentMs_.push_back(ms);
    else
      recentMs_[recentNext_] = ms;
    recentNext_ = (recentNext_ + 1) % kRecent;
  }
  GST_LOG_OBJECT(element_, "frame %" G_GUINT64_FORMAT " pts %" GST_TIME_FORMAT ": %.3f ms in the element",
                 f.id, GST_TIME_ARGS(f.pts), ms);
  *out = buffer;
  return GST_FLOW_OK;
}

GstFlowReturn FrameStream::next(GstBuffer** out) {
  *out = nullptr;
  std::size_t depth;
  {
    std::lock_guard lock(mutex_);
    depth = depth_;
  }
  if (!pipeline_ || pending_.size() < depth) return GST_FLOW_OK;
  return produce(out);
}

GstFlowReturn FrameStream::drain() {
  GstFlowReturn ret = GST_FLOW_OK;
  while (!pending_.empty() && ret == GST_FLOW_OK) {
    GstBuffer* out = nullptr;
    ret = produce(&out);
    if (ret == GST_FLOW_OK) ret = gst_pad_push(GST_BASE_TRANSFORM_SRC_PAD(element_), out);
  }
  if (ret != GST_FLOW_OK) discard();
  return ret;
}

void FrameStream::discard() noexcept {
  while (!pending_.empty()) {
    try {
      if (pipeline_) pipeline_->wait(pending_.front().id);
    } catch (const std::exception& e) {
      GST_WARNING_OBJECT(element_, "dropping an in-flight frame: %s", e.what());
    }
    pending_.pop_front();
  }
}

void FrameStream::close() noexcept {
  discard();
  pipeline_.reset();
  backend_.reset();
  deviceIndex_ = -1;
  failedCaps_.reset();
}

void FrameStream::addLatency(GstQuery* query) const {
  gboolean live = FALSE;
  GstClockTime min = 0, max = GST_CLOCK_TIME_NONE;
  gst_query_parse_latency(query, &live, &min, &max);
  GstClockTime added;
  {
    std::lock_guard lock(mutex_);
    added = addedLatency_;
  }
  min += added;
  if (GST_CLOCK_TIME_IS_VALID(max)) max += added;
  GST_DEBUG_OBJECT(element_, "adding %" GST_TIME_FORMAT " of latency", GST_TIME_ARGS(added));
  gst_query_set_latency(query, live, min, max);
}

double FrameStream::lastLatencyMs() const {
  std::lock_guard lock(mutex_);
  return lastMs_;
}

double FrameStream::medianLatencyMs() const {
  std::vector<double> v;
  {
    std::lock_guard lock(mutex_);
    v = recentMs_;
  }
  if (v.empty()) return 0.0;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

}  // namespace strand::gst
