#include "strand_frangi_element.hpp"

#include <gst/video/video.h>

#include <array>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <new>
#include <optional>
#include <string>
#include <vector>

#include "frame_stream.hpp"
#include "mapped_frame.hpp"
#include "property_binding.hpp"
#include "property_enums.hpp"
#include "settings_parse.hpp"
#include "sink_events.hpp"
#include "strand/error.hpp"
#include "strand/pipeline.hpp"
#include "strand/stages.hpp"
#include "vesselness_overlay.hpp"
#include "video_formats.hpp"

GST_DEBUG_CATEGORY_EXTERN(strand_gst_debug);
#define GST_CAT_DEFAULT strand_gst_debug

namespace {

using namespace strand;
using namespace strand::gst;

// What the properties hold; copied under the object lock when a pipeline
// is built.
struct FrangiSettings {
  BackendKind backend = BackendKind::Cpu;
  int device = 0;
  std::string sigmas = "2";
  Polarity polarity = Polarity::Bright;
  double c = 0.0;  // 0: auto, as `strand frangi`
  FrangiBlur blur = FrangiBlur::None;
  double blurSigma = 1.5;
  FrangiOutput output = FrangiOutput::Vesselness;
  int framesInFlight = 2;
};

struct FrangiState {
  explicit FrangiState(GstBaseTransform* element) : stream(element) {}
  FrangiSettings settings;  // GST_OBJECT_LOCK
  FrameStream stream;       // streaming thread (and start/stop)
  GstVideoInfo inInfo{};
};

FrangiParams frangiParamsOf(const FrangiSettings& s) {
  FrangiParams p;
  p.sigmas = parseSigmas(s.sigmas);
  p.polarity = s.polarity;
  p.cAuto = s.c == 0.0;
  if (!p.cAuto) p.c = static_cast<float>(s.c);
  return p;
}

std::optional<BlurParams> blurParamsOf(const FrangiSettings& s) {
  if (s.blur == FrangiBlur::None) return std::nullopt;
  BlurParams b;
  b.sigma = static_cast<float>(s.blurSigma);
  b.mode = s.blur == FrangiBlur::Sign ? BlurMode::Sign : BlurMode::Tensor;
  return b;
}

// |B(V')|: the blurred direction field's magnitude, the response when a
// blur is on.
Image magnitudeOf(const Image& field) {
  Image m(field.width(), field.height(), 1);
  for (int y = 0; y < field.height(); ++y)
    for (int x = 0; x < field.width(); ++x) m.at(x, y) = std::hypot(field.at(x, y, 0), field.at(x, y, 1));
  return m;
}

}  // namespace

struct _GstStrandFrangi {
  GstBaseTransform parent;
  FrangiState state;
};

G_DEFINE_TYPE(GstStrandFrangi, gst_strand_frangi, GST_TYPE_BASE_TRANSFORM)
GST_ELEMENT_REGISTER_DEFINE(strandfrangi, "strandfrangi", GST_RANK_NONE, GST_TYPE_STRAND_FRANGI)

namespace {

enum {
  PROP_0,
  PROP_BACKEND,
  PROP_DEVICE,
  PROP_SIGMAS,
  PROP_POLARITY,
  PROP_C,
  PROP_BLUR,
  PROP_BLUR_SIGMA,
  PROP_OUTPUT,
  PROP_FRAMES_IN_FLIGHT,
  PROP_LATENCY_MS,
  PROP_LATENCY_MEDIAN_MS,
};

using S = FrangiSettings;
// The settable properties; the latency ones are read-only and answered apart.
constexpr std::array kFrangiProperties{
    bindField<S, &S::backend>(PROP_BACKEND),
    bindField<S, &S::device>(PROP_DEVICE),
    bindField<S, &S::sigmas>(PROP_SIGMAS),
    bindField<S, &S::polarity>(PROP_POLARITY),
    bindField<S, &S::c>(PROP_C),
    bindField<S, &S::blur>(PROP_BLUR),
    bindField<S, &S::blurSigma>(PROP_BLUR_SIGMA),
    bindField<S, &S::output>(PROP_OUTPUT),
    bindField<S, &S::framesInFlight>(PROP_FRAMES_IN_FLIGHT),
};

GstStaticPadTemplate sinkTemplate = GST_STATIC_PAD_TEMPLATE(
    "sink", GST_PAD_SINK, GST_PAD_ALWAYS, GST_STATIC_CAPS(GST_VIDEO_CAPS_MAKE(STRAND_GST_INPUT_FORMATS)));
GstStaticPadTemplate srcTemplate = GST_STATIC_PAD_TEMPLATE(
    "src", GST_PAD_SRC, GST_PAD_ALWAYS,
    GST_STATIC_CAPS("video/x-strand-float, format=(string)GRAY32F, width=" GST_VIDEO_SIZE_RANGE
                    ", height=" GST_VIDEO_SIZE_RANGE ", framerate=" GST_VIDEO_FPS_RANGE
                    "; " GST_VIDEO_CAPS_MAKE(STRAND_GST_INPUT_FORMATS)));

FrangiState& stateOf(gpointer object) {
  return GST_STRAND_FRANGI(object)->state;
}

void frangiSetProperty(GObject* object, guint id, const GValue* value, GParamSpec* pspec) {
  auto* self = GST_STRAND_FRANGI(object);
  if (id == PROP_LATENCY_MS || id == PROP_LATENCY_MEDIAN_MS) return;
  if (!settableNow(GST_ELEMENT(self), pspec)) return;
  GST_OBJECT_LOCK(self);
  const bool known =
      setBoundProperty<FrangiSettings>(std::span{kFrangiProperties}, id, self->state.settings, value);
  GST_OBJECT_UNLOCK(self);
  if (!known) G_OBJECT_WARN_INVALID_PROPERTY_ID(object, id, pspec);
  if (id == PROP_OUTPUT) gst_base_transform_reconfigure_src(GST_BASE_TRANSFORM(self));
}

void frangiGetProperty(GObject* object, guint id, GValue* value, GParamSpec* pspec) {
  auto* self = GST_STRAND_FRANGI(object);
  if (id == PROP_LATENCY_MS) return g_value_set_double(value, self->state.stream.lastLatencyMs());
  if (id == PROP_LATENCY_MEDIAN_MS) return g_value_set_double(value, self->state.stream.medianLatencyMs());
  GST_OBJECT_LOCK(self);
  const bool known =
      getBoundProperty<FrangiSettings>(std::span{kFrangiProperties}, id, self->state.settings, value);
  GST_OBJECT_UNLOCK(self);
  if (!known) G_OBJECT_WARN_INVALID_PROPERTY_ID(object, id, pspec);
}

FrangiOutput outputOf(GstStrandFrangi* self) {
  GST_OBJECT_LOCK(self);
  const FrangiOutput output = self->state.settings.output;
  GST_OBJECT_UNLOCK(self);
  return output;
}

GstCaps* frangiTransformCaps(GstBaseTransform* trans, GstPadDirection direction, GstCaps* caps,
                             GstCaps* filter) {
  const bool overlay = outputOf(GST_STRAND_FRANGI(trans)) == FrangiOutput::Overlay;
  GstCaps* result = gst_caps_new_empty();
  for (guint i = 0; i < gst_caps_get_size(caps); ++i) {
    const GstStructure* s = gst_caps_get_structure(caps, i);
    if (overlay) {
      // The picture keeps the input's format and size.
      if (gst_structure_has_name(s, "video/x-raw"))
        result = gst_caps_merge(result, gst_caps_new_full(gst_structure_copy(s), nullptr));
    } else if (direction == GST_PAD_SINK) {
      result = gst_caps_merge(result, floatCapsLike(s, kGrey32F));
    } else if (gst_structure_has_name(s, kFloatMediaType)) {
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

gboolean frangiSetCaps(GstBaseTransform* trans, GstCaps* incaps, GstCaps* outcaps) {
  auto* self = GST_STRAND_FRANGI(trans);
  FrangiState& st = self->state;
  GstVideoInfo info;
  if (!gst_video_info_from_caps(&info, incaps)) {
    GST_ELEMENT_ERROR(self, CORE, NEGOTIATION, ("strandfrangi: cannot read the input caps"),
                      ("%" GST_PTR_FORMAT, static_cast<gpointer>(incaps)));
    return FALSE;
  }
  GST_OBJECT_LOCK(self);
  const FrangiSettings s = st.settings;
  GST_OBJECT_UNLOCK(self);
  GST_DEBUG_OBJECT(self, "in %" GST_PTR_FORMAT " out %" GST_PTR_FORMAT, static_cast<gpointer>(incaps),
                   static_cast<gpointer>(outcaps));
  if (st.stream.failedBefore(incaps)) return FALSE;
  const bool ok = guarded(GST_ELEMENT(self), [&] {
    require(s.framesInFlight >= 1, ErrorCode::InvalidArgument, "frames-in-flight", "must be at least 1");
    const int width = GST_VIDEO_INFO_WIDTH(&info), height = GST_VIDEO_INFO_HEIGHT(&info);
    const FrangiParams params = frangiParamsOf(s);
    params.validate(width, height);
    const auto blur = blurParamsOf(s);
    if (blur) blur->validate(width, height);
    Backend& backend = st.stream.backend(s.backend, s.device);
    PipelineOptions options;
    options.framesInFlight = s.framesInFlight;
    options.warmupFrames = 0;
    const std::string port = blur ? "blurred_direction" : "vesselness";
    options.readback = {port};
    auto pipeline = std::make_unique<Pipeline>(backend, width, height, options);
    pipeline->add(makeFrangiStage(params));
    if (blur) pipeline->add(makeDirectionalBlurStage(*blur));
    const bool overlay = s.output == FrangiOutput::Overlay;
    FrameStream::Render render = [info, port, overlay, blurred = blur.has_value()](PendingFrame& f,
                                                                                   FrameResult& r) {
      Image& out = r.outputs.at(port);
      Image response = blurred ? magnitudeOf(out) : std::move(out);
      if (!overlay) return floatBufferOf(std::move(response));
      return vesselnessOverlayBuffer(response, info, f.input.get());
    };
    st.stream.start(std::move(pipeline), s.framesInFlight, frameDurationOf(info), std::move(render));
    st.inInfo = info;
  });
  if (!ok) st.stream.rememberFailedCaps(incaps);
  return ok;
}

GstFlowReturn frangiSubmit(GstBaseTransform* trans, gboolean discont, GstBuffer* input) {
  const auto arrived = std::chrono::steady_clock::now();
  auto* self = GST_STRAND_FRANGI(trans);
  const GstFlowReturn ret =
      GST_BASE_TRANSFORM_CLASS(gst_strand_frangi_parent_class)->submit_input_buffer(trans, discont, input);
  if (ret != GST_FLOW_OK) return ret;
  BufferRef buffer(trans->queued_buf);
  trans->queued_buf = nullptr;
  if (!buffer) return GST_FLOW_OK;
  FrangiState& st = self->state;
  if (!st.stream.pipeline()) return GST_FLOW_NOT_NEGOTIATED;
  std::uint64_t id = 0;
  const bool ok = guarded(GST_ELEMENT(self), [&] {
    MappedFrame frame(st.inInfo, buffer.get(), GST_MAP_READ, "strandfrangi input");
    id = st.stream.pipeline()->submit(imageViewOf(frame.frame()));
  });
  if (!ok) return GST_FLOW_ERROR;
  st.stream.add(id, buffer.get(), outputOf(self) == FrangiOutput::Overlay, arrived);
  return GST_FLOW_OK;
}

GstFlowReturn frangiGenerate(GstBaseTransform* trans, GstBuffer** out) {
  return GST_STRAND_FRANGI(trans)->state.stream.next(out);
}

gboolean frangiSinkEvent(GstBaseTransform* trans, GstEvent* event) {
  handleSinkEvent(trans, stateOf(trans).stream, event);
  return GST_BASE_TRANSFORM_CLASS(gst_strand_frangi_parent_class)->sink_event(trans, event);
}

gboolean frangiQuery(GstBaseTransform* trans, GstPadDirection direction, GstQuery* query) {
  const gboolean ok =
      GST_BASE_TRANSFORM_CLASS(gst_strand_frangi_parent_class)->query(trans, direction, query);
  if (ok && direction == GST_PAD_SRC && GST_QUERY_TYPE(query) == GST_QUERY_LATENCY)
    stateOf(trans).stream.addLatency(query);
  return ok;
}

gboolean frangiStop(GstBaseTransform* trans) {
  stateOf(trans).stream.close();
  return TRUE;
}

void frangiFinalize(GObject* object) {
  stateOf(object).~FrangiState();
  G_OBJECT_CLASS(gst_strand_frangi_parent_class)->finalize(object);
}

}  // namespace

static void gst_strand_frangi_class_init(GstStrandFrangiClass* klass) {
  auto* gobject = G_OBJECT_CLASS(klass);
  auto* element = GST_ELEMENT_CLASS(klass);
  auto* trans = GST_BASE_TRANSFORM_CLASS(klass);
  gobject->set_property = frangiSetProperty;
  gobject->get_property = frangiGetProperty;
  gobject->finalize = frangiFinalize;
  constexpr auto rw =
      static_cast<GParamFlags>(G_PARAM_READWRITE | G_PARAM_STATIC_STRINGS | GST_PARAM_MUTABLE_READY);
  constexpr auto ro = static_cast<GParamFlags>(G_PARAM_READABLE | G_PARAM_STATIC_STRINGS);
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
      gobject, PROP_SIGMAS,
      g_param_spec_string(
          "sigmas", "Sigmas",
          "Gaussian scales in pixels, comma-separated (\"1,2,3\"); several give the per-pixel "
          "maximum response",
          "2", rw));
  g_object_class_install_property(
      gobject, PROP_POLARITY,
      g_param_spec_enum("polarity", "Polarity", "Which ridges respond: bright on dark, or dark on bright",
                        polarityEnumType(), static_cast<gint>(Polarity::Bright), rw));
  g_object_class_install_property(
      gobject, PROP_C,
      g_param_spec_double(
          "c", "c",
          "Structureness sensitivity for frames scaled to [0,1]; 0 = auto (max S / 2 per scale "
          "and frame, as `strand frangi`)",
          0.0, G_MAXFLOAT, 0.0, rw));
  g_object_class_install_property(
      gobject, PROP_BLUR,
      g_param_spec_enum("blur", "Blur",
                        "Directional blur of V' = v1 V; when on, the response is |blurred V'| instead of V",
                        frangiBlurEnumType(), static_cast<gint>(FrangiBlur::None), rw));
  g_object_class_install_property(
      gobject, PROP_BLUR_SIGMA,
      g_param_spec_double("blur-sigma", "Blur sigma", "Gaussian window sigma of the directional blur, pixels",
                          0.1, 100.0, 1.5, rw));
  g_object_class_install_property(
      gobject, PROP_OUTPUT,
      g_param_spec_enum("output", "Output",
                        "vesselness: the response as video/x-strand-float, format=GRAY32F; overlay: drawn "
                        "over the input in its own format (colour tinted red, grey brightened)",
                        frangiOutputEnumType(), static_cast<gint>(FrangiOutput::Vesselness), rw));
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

  gst_element_class_set_static_metadata(element, "Strand Frangi vesselness", "Filter/Analyzer/Video",
                                        "Frangi vesselness (thin bright or dark ridges) of each frame on a "
                                        "Strand cpu, Vulkan or OpenCL backend",
                                        "Strand");
  gst_element_class_add_static_pad_template(element, &sinkTemplate);
  gst_element_class_add_static_pad_template(element, &srcTemplate);
  gst_type_mark_as_plugin_api(backendEnumType(), static_cast<GstPluginAPIFlags>(0));
  gst_type_mark_as_plugin_api(polarityEnumType(), static_cast<GstPluginAPIFlags>(0));
  gst_type_mark_as_plugin_api(frangiBlurEnumType(), static_cast<GstPluginAPIFlags>(0));
  gst_type_mark_as_plugin_api(frangiOutputEnumType(), static_cast<GstPluginAPIFlags>(0));

  trans->transform_caps = frangiTransformCaps;
  trans->set_caps = frangiSetCaps;
  trans->submit_input_buffer = frangiSubmit;
  trans->generate_output = frangiGenerate;
  trans->sink_event = frangiSinkEvent;
  trans->query = frangiQuery;
  trans->stop = frangiStop;
  trans->passthrough_on_same_caps = FALSE;
}

static void gst_strand_frangi_init(GstStrandFrangi* self) {
  new (&self->state) FrangiState(GST_BASE_TRANSFORM(self));
  gst_base_transform_set_qos_enabled(GST_BASE_TRANSFORM(self), FALSE);
}
