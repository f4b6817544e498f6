#include "strand_flow_element.hpp"

#include <gst/video/video.h>

#include <array>
#include <chrono>
#include <map>
#include <memory>
#include <new>
#include <optional>
#include <string>

#include "frame_stream.hpp"
#include "mapped_frame.hpp"
#include "property_binding.hpp"
#include "property_enums.hpp"
#include "settings_parse.hpp"
#include "sink_events.hpp"
#include "strand/error.hpp"
#include "strand/flow_colour.hpp"
#include "strand/pipeline.hpp"
#include "strand/stages.hpp"
#include "video_formats.hpp"

GST_DEBUG_CATEGORY_EXTERN(strand_gst_debug);
#define GST_CAT_DEFAULT strand_gst_debug

namespace {

using namespace strand;
using namespace strand::gst;

#define STRAND_GST_WHEEL_FORMATS "{ BGRx, RGBx }"

struct FlowSettings {
  BackendKind backend = BackendKind::Cpu;
  int device = 0;
  FlowParams params;  // the engine's defaults
  double maxMagnitude = 0.0;
  FlowOutput output = FlowOutput::Wheel;
  int framesInFlight = 2;
};

struct FlowState {
  explicit FlowState(GstBaseTransform* element) : stream(element) {}
  FlowSettings settings;  // GST_OBJECT_LOCK
  FrameStream stream;     // streaming thread (and start/stop)
  GstVideoInfo inInfo{};
  // The last frame submitted, as the engine's grey image: the "previous"
  // input of the next one. Empty at the start, after a flush and a caps change.
  std::optional<Image> previous;
};

}  // namespace

struct _GstStrandFlow {
  GstBaseTransform parent;
  FlowState state;
};

G_DEFINE_TYPE(GstStrandFlow, gst_strand_flow, GST_TYPE_BASE_TRANSFORM)
GST_ELEMENT_REGISTER_DEFINE(strandflow, "strandflow", GST_RANK_NONE, GST_TYPE_STRAND_FLOW)

namespace {

enum {
  PROP_0,
  PROP_BACKEND,
  PROP_DEVICE,
  PROP_ALPHA,
  PROP_GAMMA,
  PROP_ETA,
  PROP_LEVELS,
  PROP_ITERATIONS,
  PROP_SOR_ITERATIONS,
  PROP_PRESMOOTH,
  PROP_MAX_MAGNITUDE,
  PROP_OUTPUT,
  PROP_FRAMES_IN_FLIGHT,
  PROP_LATENCY_MS,
  PROP_LATENCY_MEDIAN_MS,
};

using S = FlowSettings;
using P = FlowParams;
// The settable properties; the latency ones are read-only and answered apart.
constexpr std::array kFlowProperties{
    bindField<S, &S::backend>(PROP_BACKEND),
    bindField<S, &S::device>(PROP_DEVICE),
    bindField<S, &S::params, &P::alpha>(PROP_ALPHA),
    bindField<S, &S::params, &P::gamma>(PROP_GAMMA),
    bindField<S, &S::params, &P::eta>(PROP_ETA),
    bindField<S, &S::params, &P::levels>(PROP_LEVELS),
    bindField<S, &S::params, &P::outerIterations>(PROP_ITERATIONS),
    bindField<S, &S::params, &P::sorIterations>(PROP_SOR_ITERATIONS),
    bindField<S, &S::params, &P::presmooth>(PROP_PRESMOOTH),
    bindField<S, &S::maxMagnitude>(PROP_MAX_MAGNITUDE),
    bindField<S, &S::output>(PROP_OUTPUT),
    bindField<S, &S::framesInFlight>(PROP_FRAMES_IN_FLIGHT),
};

GstStaticPadTemplate sinkTemplate = GST_STATIC_PAD_TEMPLATE(
    "sink", GST_PAD_SINK, GST_PAD_ALWAYS, GST_STATIC_CAPS(GST_VIDEO_CAPS_MAKE(STRAND_GST_INPUT_FORMATS)));
GstStaticPadTemplate srcTemplate = GST_STATIC_PAD_TEMPLATE(
    "src", GST_PAD_SRC, GST_PAD_ALWAYS,
    GST_STATIC_CAPS(GST_VIDEO_CAPS_MAKE(
        STRAND_GST_WHEEL_FORMATS) "; video/x-strand-float, format=(string)UV32F, width=" GST_VIDEO_SIZE_RANGE
                                  ", height=" GST_VIDEO_SIZE_RANGE ", framerate=" GST_VIDEO_FPS_RANGE));

FlowState& stateOf(gpointer object) {
  return GST_STRAND_FLOW(object)->state;
}

void flowSetProperty(GObject* object, guint id, const GValue* value, GParamSpec* pspec) {
  auto* self = GST_STRAND_FLOW(object);
  if (id == PROP_LATENCY_MS || id == PROP_LATENCY_MEDIAN_MS) return;
  if (!settableNow(GST_ELEMENT(self), pspec)) return;
  GST_OBJECT_LOCK(self);
  const bool known =
      setBoundProperty<FlowSettings>(std::span{kFlowProperties}, id, self->state.settings, value);
  GST_OBJECT_UNLOCK(self);
  if (!known) G_OBJECT_WARN_INVALID_PROPERTY_ID(object, id, pspec);
  if (id == PROP_OUTPUT) gst_base_transform_reconfigure_src(GST_BASE_TRANSFORM(self));
}

void flowGetProperty(GObject* object, guint id, GValue* value, GParamSpec* pspec) {
  auto* self = GST_STRAND_FLOW(object);
  if (id == PROP_LATENCY_MS) return g_value_set_double(value, self->state.stream.lastLatencyMs());
  if (id == PROP_LATENCY_MEDIAN_MS) return g_value_set_double(value, self->state.stream.medianLatencyMs());
  GST_OBJECT_LOCK(self);
  const bool known =
      getBoundProperty<FlowSettings>(std::span{kFlowProperties}, id, self->state.settings, value);
  GST_OBJECT_UNLOCK(self);
  if (!known) G_OBJECT_WARN_INVALID_PROPERTY_ID(object, id, pspec);
}

FlowOutput outputOf(GstStrandFlow* self) {
  GST_OBJECT_LOCK(self);
  const FlowOutput output = self->state.settings.output;
  GST_OBJECT_UNLOCK(self);
  return output;
}

GstCaps* wheelCapsLike(const GstStructure* like) {
  GstCaps* caps = gst_caps_from_string("video/x-raw, format=(string)" STRAND_GST_WHEEL_FORMATS);
  GstStructure* s = gst_caps_get_structure(caps, 0);
  for (const char* field : {"width", "height", "framerate"}) {
    if (const GValue* v = gst_structure_get_value(like, field)) gst_structure_set_value(s, field, v);
  }
  return caps;
}

GstCaps* flowTransformCaps(GstBaseTransform* trans, GstPadDirection direction, GstCaps* caps,
                           GstCaps* filter) {
  const FlowOutput output = outputOf(GST_STRAND_FLOW(trans));
  GstCaps* result = gst_caps_new_empty();
  for (guint i = 0; i < gst_caps_get_size(caps); ++i) {
    const GstStructure* s = gst_caps_get_structure(caps, i);
    if (direction == GST_PAD_SINK) {
      result =
          gst_caps_merge(result, output == FlowOutput::Wheel ? wheelCapsLike(s) : floatCapsLike(s, kFlow32F));
    } else if (gst_structure_has_name(s, output == FlowOutput::Wheel ? "video/x-raw" : kFloatMediaType)) {
      result = gst_caps_merge(result, rawCapsLike(s));
    }
  }
  if (filter) {
    GstCaps* both = gst_caps_intersect_full(filter, result, GST_CAPS_INTERSECT_FIRST);
    gst_caps_unref(result);
    result = both;
  }
  GST_DEBUG_OBJECT(trans, "transformed %" GST_PTR_FORMAT " into %" GST_PTR_FORMAT,
                   static_cast<gpointer>(caps), static_cast<gpointer>(result));
  return result;
}

gboolean flowSetCaps(GstBaseTransform* trans, GstCaps* incaps, GstCaps* outcaps) {
  auto* self = GST_STRAND_FLOW(trans);
  FlowState& st = self->state;
  GstVideoInfo info;
  if (!gst_video_info_from_caps(&info, incaps)) {
    GST_ELEMENT_ERROR(self, CORE, NEGOTIATION, ("strandflow: cannot read the input caps"),
                      ("%" GST_PTR_FORMAT, static_cast<gpointer>(incaps)));
    return FALSE;
  }
  GST_OBJECT_LOCK(self);
  const FlowSettings s = st.settings;
  GST_OBJECT_UNLOCK(self);
  const bool wheel = s.output == FlowOutput::Wheel;
  GstVideoInfo outInfo;
  if (wheel && !gst_video_info_from_caps(&outInfo, outcaps)) {
    GST_ELEMENT_ERROR(self, CORE, NEGOTIATION, ("strandflow: cannot read the output caps"),
                      ("%" GST_PTR_FORMAT, static_cast<gpointer>(outcaps)));
    return FALSE;
  }
  GST_DEBUG_OBJECT(self, "in %" GST_PTR_FORMAT " out %" GST_PTR_FORMAT, static_cast<gpointer>(incaps),
                   static_cast<gpointer>(outcaps));
  if (st.stream.failedBefore(incaps)) return FALSE;
  const bool ok = guarded(GST_ELEMENT(self), [&] {
    require(s.framesInFlight >= 1, ErrorCode::InvalidArgument, "frames-in-flight", "must be at least 1");
    const int width = GST_VIDEO_INFO_WIDTH(&info), height = GST_VIDEO_INFO_HEIGHT(&info);
    s.params.validate(width, height);
    Backend& backend = st.stream.backend(s.backend, s.device);
    PipelineOptions options;
    options.inputs = {{"previous", 1}, {"image", 1}};
    options.framesInFlight = s.framesInFlight;
    options.warmupFrames = 0;
    options.readback = {"flow"};
    auto pipeline = std::make_unique<Pipeline>(backend, width, height, options);
    pipeline->add(makeOpticalFlowStage(s.params));
    const auto maxMagnitude = static_cast<float>(s.maxMagnitude);
    FrameStream::Render render = [wheel, outInfo, maxMagnitude](PendingFrame&, FrameResult& r) {
      Image& flow = r.outputs.at("flow");
      if (!wheel) return floatBufferOf(std::move(flow));
      GstBuffer* out = gst_buffer_new_allocate(nullptr, GST_VIDEO_INFO_SIZE(&outInfo), nullptr);
      require(out != nullptr, ErrorCode::DeviceFailure, "strandflow", "could not allocate an output buffer");
      try {
        MappedFrame picture(outInfo, out, GST_MAP_WRITE, "strandflow output");
        GstVideoFrame& f = picture.frame();
        const auto order =
            GST_VIDEO_FRAME_FORMAT(&f) == GST_VIDEO_FORMAT_BGRx ? ColourOrder::Bgr : ColourOrder::Rgb;
        drawFlowColourWheel(flow, maxMagnitude, order, 4,
                            static_cast<std::uint8_t*>(GST_VIDEO_FRAME_PLANE_DATA(&f, 0)),
                            GST_VIDEO_FRAME_PLANE_STRIDE(&f, 0));
      } catch (...) {
        gst_buffer_unref(out);
        throw;
      }
      return out;
    };
    st.stream.start(std::move(pipeline), s.framesInFlight, frameDurationOf(info), std::move(render));
    st.inInfo = info;
    st.previous.reset();
  });
  if (!ok) st.stream.rememberFailedCaps(incaps);
  return ok;
}

GstFlowReturn flowSubmit(GstBaseTransform* trans, gboolean discont, GstBuffer* input) {
  const auto arrived = std::chrono::steady_clock::now();
  auto* self = GST_STRAND_FLOW(trans);
  const GstFlowReturn ret =
      GST_BASE_TRANSFORM_CLASS(gst_strand_flow_parent_class)->submit_input_buffer(trans, discont, input);
  if (ret != GST_FLOW_OK) return ret;
  BufferRef buffer(trans->queued_buf);
  trans->queued_buf = nullptr;
  if (!buffer) return GST_FLOW_OK;
  FlowState& st = self->state;
  if (!st.stream.pipeline()) return GST_FLOW_NOT_NEGOTIATED;
  std::uint64_t id = 0;
  const bool ok = guarded(GST_ELEMENT(self), [&] {
    MappedFrame frame(st.inInfo, buffer.get(), GST_MAP_READ, "strandflow input");
    Image grey = toGreyImage(imageViewOf(frame.frame()), "strandflow input");
    // The first frame of a stream pairs with itself: its flow is zero, and
    // every input buffer has its output.
    const Image& previous = st.previous ? *st.previous : grey;
    id = st.stream.pipeline()->submit(std::map<std::string, Image>{{"previous", previous}, {"image", grey}});
    st.previous = std::move(grey);
  });
  if (!ok) return GST_FLOW_ERROR;
  st.stream.add(id, buffer.get(), false, arrived);
  return GST_FLOW_OK;
}

GstFlowReturn flowGenerate(GstBaseTransform* trans, GstBuffer** out) {
  return stateOf(trans).stream.next(out);
}

gboolean flowSinkEvent(GstBaseTransform* trans, GstEvent* event) {
  FlowState& st = stateOf(trans);
  if (handleSinkEvent(trans, st.stream, event)) st.previous.reset();
  return GST_BASE_TRANSFORM_CLASS(gst_strand_flow_parent_class)->sink_event(trans, event);
}

gboolean flowQuery(GstBaseTransform* trans, GstPadDirection direction, GstQuery* query) {
  const gboolean ok = GST_BASE_TRANSFORM_CLASS(gst_strand_flow_parent_class)->query(trans, direction, query);
  if (ok && direction == GST_PAD_SRC && GST_QUERY_TYPE(query) == GST_QUERY_LATENCY)
    stateOf(trans).stream.addLatency(query);
  return ok;
}

gboolean flowStop(GstBaseTransform* trans) {
  FlowState& st = stateOf(trans);
  st.stream.close();
  st.previous.reset();
  return TRUE;
}

void flowFinalize(GObject* object) {
  stateOf(object).~FlowState();
  G_OBJECT_CLASS(gst_strand_flow_parent_class)->finalize(object);
}

}  // namespace

static void gst_strand_flow_class_init(GstStrandFlowClass* klass) {
  auto* gobject = G_OBJECT_CLASS(klass);
  auto* element = GST_ELEMENT_CLASS(klass);
  auto* trans = GST_BASE_TRANSFORM_CLASS(klass);
  gobject->set_property = flowSetProperty;
  gobject->get_property = flowGetProperty;
  gobject->finalize = flowFinalize;
  constexpr auto rw =
      static_cast<GParamFlags>(G_PARAM_READWRITE | G_PARAM_STATIC_STRINGS | GST_PARAM_MUTABLE_READY);
  constexpr auto ro = static_cast<GParamFlags>(G_PARAM_READABLE | G_PARAM_STATIC_STRINGS);
  const FlowParams d;
  g_object_class_install_property(
      gobject, PROP_BACKEND,
      g_param_spec_enum("backend", "Backend", "Where the engine runs: cpu, vulkan or opencl",
                        backendEnumType(), static_cast<gint>(BackendKind::Cpu), rw));
  g_object_class_install_property(
      gobject, PROP_DEVICE,
      g_param_spec_int("device", "Device",
                       "Index of the device within the backend (as `strand info` lists them)", 0, G_MAXINT, 0,
                       rw));
  g_object_class_install_property(
      gobject, PROP_ALPHA,
      g_param_spec_double("alpha", "Alpha",
                          "Smoothness weight for frames in [0,1]: larger gives a smoother flow with rounder "
                          "motion boundaries",
                          0.0, G_MAXFLOAT, d.alpha, rw));
  g_object_class_install_property(
      gobject, PROP_GAMMA,
      g_param_spec_double("gamma", "Gamma", "Weight of gradient constancy against grey-value constancy", 0.0,
                          G_MAXFLOAT, d.gamma, rw));
  g_object_class_install_property(
      gobject, PROP_ETA,
      g_param_spec_double("eta", "Eta", "Pyramid scale factor per level (0 < eta < 1)", 0.01, 0.99, d.eta,
                          rw));
  g_object_class_install_property(
      gobject, PROP_LEVELS,
      g_param_spec_int("levels", "Levels", "Pyramid levels; 0 = as many as fit (coarsest side >= 8 px)", 0,
                       64, d.levels, rw));
  g_object_class_install_property(
      gobject, PROP_ITERATIONS,
      g_param_spec_int("iterations", "Iterations", "Warping (fixed-point) iterations per pyramid level", 1,
                       1000, d.outerIterations, rw));
  g_object_class_install_property(
      gobject, PROP_SOR_ITERATIONS,
      g_param_spec_int("sor-iterations", "SOR iterations", "Red-black SOR sweeps per inner iteration", 1,
                       1000, d.sorIterations, rw));
  g_object_class_install_property(
      gobject, PROP_PRESMOOTH,
      g_param_spec_double("presmooth", "Pre-smoothing",
                          "Gaussian sigma applied to both frames first, pixels (0 = off)", 0.0, 100.0,
                          d.presmooth, rw));
  g_object_class_install_property(
      gobject, PROP_MAX_MAGNITUDE,
      g_param_spec_double("max-magnitude", "Max magnitude",
                          "Motion in pixels drawn fully saturated by output=wheel; 0 = each frame's largest",
                          0.0, G_MAXFLOAT, 0.0, rw));
  g_object_class_install_property(
      gobject, PROP_OUTPUT,
      g_param_spec_enum("output", "Output",
                        "wheel: the Middlebury colour coding as RGBx / BGRx; vectors: (u, v) in pixels as "
                        "video/x-strand-float, format=UV32F",
                        flowOutputEnumType(), static_cast<gint>(FlowOutput::Wheel), rw));
  g_object_class_install_property(
      gobject, PROP_FRAMES_IN_FLIGHT,
      g_param_spec_int("frames-in-flight", "Frames in flight",
                       "Frames on the device at once; the element holds back frames-in-flight - 1 frames "
                       "(reported in the LATENCY query)",
                       1, 16, 2, rw));
  g_object_class_install_property(
      gobject, PROP_LATENCY_MS,
      g_param_spec_double("latency-ms", "Latency (ms)",
                          "Last frame's time in the element, input buffer to output buffer (wall clock, ms)",
                          0.0, G_MAXDOUBLE, 0.0, ro));
  g_object_class_install_property(
      gobject, PROP_LATENCY_MEDIAN_MS,
      g_param_spec_double("latency-median-ms", "Median latency (ms)",
                          "Median of latency-ms over the last 101 frames", 0.0, G_MAXDOUBLE, 0.0, ro));

  gst_element_class_set_static_metadata(
      element, "Strand optical flow", "Filter/Analyzer/Video",
      "Dense optical flow (Brox 2004) between consecutive frames on a Strand "
      "cpu, Vulkan or OpenCL backend; the first frame gets zero flow",
      "Strand");
  gst_element_class_add_static_pad_template(element, &sinkTemplate);
  gst_element_class_add_static_pad_template(element, &srcTemplate);
  gst_type_mark_as_plugin_api(flowOutputEnumType(), static_cast<GstPluginAPIFlags>(0));

  trans->transform_caps = flowTransformCaps;
  trans->set_caps = flowSetCaps;
  trans->submit_input_buffer = flowSubmit;
  trans->generate_output = flowGenerate;
  trans->sink_event = flowSinkEvent;
  trans->query = flowQuery;
  trans->stop = flowStop;
  trans->passthrough_on_same_caps = FALSE;
}

static void gst_strand_flow_init(GstStrandFlow* self) {
  new (&self->state) FlowState(GST_BASE_TRANSFORM(self));
  gst_base_transform_set_qos_enabled(GST_BASE_TRANSFORM(self), FALSE);
}
