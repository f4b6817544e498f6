// strandfrangi and strandflow through GstHarness (gst-check): caps for each
// input format, output size and format, timestamps, the frame of latency and
// the EOS drain, flush, renegotiation, device errors, and values against the
// engine's own segment() / estimateFlow() on every backend present. Then
// gst-launch-1.0 and gst-inspect-1.0 against the plugin in the build tree.
#include <gst/check/gstharness.h>
#include <gst/gst.h>
#include <gst/video/video.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "gst_test_frames.hpp"
#include "strand/eval/tolerances.hpp"
#include "strand/optical_flow.hpp"
#include "strand/segmentation.hpp"
#include "support/test_support.hpp"

namespace strand::gst::test {
namespace {

namespace tolerance = strand::eval::tolerance;
using strand::test::availableBackends;
using strand::test::makeBackend;

struct HarnessTeardown {
  void operator()(GstHarness* h) const { gst_harness_teardown(h); }
};
using Harness = std::unique_ptr<GstHarness, HarnessTeardown>;
struct BufferUnref {
  void operator()(GstBuffer* b) const { gst_buffer_unref(b); }
};
using Buffer = std::unique_ptr<GstBuffer, BufferUnref>;

constexpr int kW = 128, kH = 96;

Harness harness(const std::string& launch) {
  Harness h(gst_harness_new_parse(launch.c_str()));
  EXPECT_NE(h, nullptr) << launch;
  return h;
}

std::vector<Buffer> pullAll(GstHarness* h) {
  std::vector<Buffer> out;
  while (GstBuffer* b = gst_harness_try_pull(h)) out.emplace_back(b);
  return out;
}

// The caps the element last put out.
std::string outputCaps(GstHarness* h) {
  GstCaps* caps = gst_pad_get_current_caps(h->sinkpad);
  if (!caps) return "(none)";
  gchar* s = gst_caps_to_string(caps);
  std::string out = s;
  g_free(s);
  gst_caps_unref(caps);
  return out;
}

std::string backendName(BackendKind kind) {
  return toString(kind);
}

FrangiParams frangiParams(Polarity polarity) {
  FrangiParams p;
  p.sigmas = {2.0f};
  p.cAuto = true;
  p.polarity = polarity;
  return p;
}

// The engine's V for the frame, on the cpu backend.
Image referenceV(const TestFrame& frame, const FrangiParams& params) {
  std::string why;
  auto cpu = makeBackend(BackendKind::Cpu, &why);
  return segment(*cpu, toGreyImage(frame.view()), params).vesselness;
}

double relativeMaxDiff(const Image& a, const Image& reference) {
  return static_cast<double>(strand::test::maxAbsDiff(a, reference)) /
         std::max(1e-30, static_cast<double>(strand::test::maxAbs(reference)));
}

// Pushes `frames` buffers of `frame`, then EOS; returns every output.
std::vector<Buffer> run(GstHarness* h, const TestFrame& frame, int frames) {
  for (int i = 0; i < frames; ++i) EXPECT_EQ(gst_harness_push(h, frame.buffer(i)), GST_FLOW_OK);
  EXPECT_TRUE(gst_harness_push_event(h, gst_event_new_eos()));
  return pullAll(h);
}

// The error messages the element posted.
std::vector<std::string> errorsOn(GstBus* bus) {
  std::vector<std::string> out;
  while (GstMessage* m = gst_bus_pop_filtered(bus, GST_MESSAGE_ERROR)) {
    GError* err = nullptr;
    gst_message_parse_error(m, &err, nullptr);
    out.push_back(err ? err->message : "(no message)");
    g_clear_error(&err);
    gst_message_unref(m);
  }
  return out;
}

// ---------------------------------------------------------------- strandfrangi

TEST(StrandFrangi, TakesEveryInputFormatAndPutsOutGrey32F) {
  const TestFrame grey8 = makeFrame(GST_VIDEO_FORMAT_GRAY8, kW, kH, linePattern(true));
  const Image expected = referenceV(grey8, frangiParams(Polarity::Bright));
  for (GstVideoFormat format :
       {GST_VIDEO_FORMAT_GRAY8, GST_VIDEO_FORMAT_GRAY16_LE, GST_VIDEO_FORMAT_BGRx, GST_VIDEO_FORMAT_RGBx,
        GST_VIDEO_FORMAT_BGRA, GST_VIDEO_FORMAT_RGBA, GST_VIDEO_FORMAT_BGR, GST_VIDEO_FORMAT_RGB}) {
    SCOPED_TRACE(gst_video_format_to_string(format));
    Harness h = harness("strandfrangi");
    gst_harness_set_src_caps_str(h.get(), rawCaps(format, kW, kH).c_str());
    const TestFrame frame = makeFrame(format, kW, kH, linePattern(true));
    const std::vector<Buffer> out = run(h.get(), frame, 2);
    ASSERT_EQ(out.size(), 2u);
    EXPECT_EQ(outputCaps(h.get()),
              "video/x-strand-float, format=(string)GRAY32F, width=(int)128, height=(int)96, "
              "framerate=(fraction)30/1");
    const Image v = floatImageOf(out[1].get(), kW, kH, 1);
    // Every format carries the same grey frame (16-bit: 257 x the 8-bit
    // values), so every format gives the GRAY8 frame's V.
    EXPECT_LE(relativeMaxDiff(v, expected), tolerance::kFrangiVesselness);
  }
}

TEST(StrandFrangi, MatchesSegmentOnEveryBackendAndRespondsOnTheLine) {
  for (BackendKind kind : availableBackends()) {
    for (Polarity polarity : {Polarity::Bright, Polarity::Dark}) {
      const bool bright = polarity == Polarity::Bright;
      SCOPED_TRACE(backendName(kind) + (bright ? " bright" : " dark"));
      Harness h =
          harness("strandfrangi sigmas=2 backend=" + backendName(kind) + (bright ? "" : " polarity=dark"));
      gst_harness_set_src_caps_str(h.get(), rawCaps(GST_VIDEO_FORMAT_GRAY8, kW, kH).c_str());
      const TestFrame frame = makeFrame(GST_VIDEO_FORMAT_GRAY8, kW, kH, linePattern(bright));
      const std::vector<Buffer> out = run(h.get(), frame, 1);
      ASSERT_EQ(out.size(), 1u);
      const Image v = floatImageOf(out[0].get(), kW, kH, 1);
      EXPECT_LE(relativeMaxDiff(v, referenceV(frame, frangiParams(polarity))), tolerance::kFrangiVesselness);
      // (64, 46) is on the line y = 0.4 x + 20; (64, 80) is 34 px off it.
      EXPECT_GT(v.at(64, 46), 0.2f);
      EXPECT_GT(v.at(64, 46), 100.0f * v.at(64, 80));
    }
  }
}

TEST(StrandFrangi, BlurGivesTheBlurredDirectionMagnitude) {
  const TestFrame frame = makeFrame(GST_VIDEO_FORMAT_GRAY8, kW, kH, linePattern(true));
  Harness h = harness("strandfrangi blur=tensor blur-sigma=2");
  gst_harness_set_src_caps_str(h.get(), rawCaps(GST_VIDEO_FORMAT_GRAY8, kW, kH).c_str());
  const std::vector<Buffer> out = run(h.get(), frame, 1);
  ASSERT_EQ(out.size(), 1u);
  const Image v = floatImageOf(out[0].get(), kW, kH, 1);
  std::string why;
  auto cpu = makeBackend(BackendKind::Cpu, &why);
  BlurParams blur;
  blur.sigma = 2.0f;
  blur.mode = BlurMode::Tensor;
  const Image b = segment(*cpu, toGreyImage(frame.view()), frangiParams(Polarity::Bright), blur).blurred;
  Image magnitude(kW, kH, 1);
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) magnitude.at(x, y) = std::hypot(b.at(x, y, 0), b.at(x, y, 1));
  EXPECT_LE(relativeMaxDiff(v, magnitude), tolerance::kBlurTensor);
  EXPECT_GT(relativeMaxDiff(v, referenceV(frame, frangiParams(Polarity::Bright))), 1e-3);  // not plain V
}

TEST(StrandFrangi, KeepsTimestampsHoldsOneFrameAndDrainsAtEos) {
  const TestFrame frame = makeFrame(GST_VIDEO_FORMAT_GRAY8, kW, kH, linePattern(true));
  for (int depth : {2, 3}) {
    SCOPED_TRACE("frames-in-flight=" + std::to_string(depth));
    Harness h = harness("strandfrangi frames-in-flight=" + std::to_string(depth));
    gst_harness_set_src_caps_str(h.get(), rawCaps(GST_VIDEO_FORMAT_GRAY8, kW, kH).c_str());
    const int n = 5;
    std::vector<Buffer> out;
    for (int i = 0; i < n; ++i) {
      ASSERT_EQ(gst_harness_push(h.get(), frame.buffer(i)), GST_FLOW_OK);
      // Frame i in; the outputs of frames up to i - (depth - 1) out.
      for (auto& b : pullAll(h.get())) out.push_back(std::move(b));
      EXPECT_EQ(static_cast<int>(out.size()), std::max(0, i + 2 - depth));
    }
    EXPECT_EQ(gst_harness_query_latency(h.get()), static_cast<GstClockTime>(depth - 1) * kFrameDuration);
    ASSERT_TRUE(gst_harness_push_event(h.get(), gst_event_new_eos()));
    for (auto& b : pullAll(h.get())) out.push_back(std::move(b));
    ASSERT_EQ(static_cast<int>(out.size()), n);
    for (int i = 0; i < n; ++i) {
      Buffer in(frame.buffer(i));
      EXPECT_EQ(GST_BUFFER_PTS(out[i].get()), GST_BUFFER_PTS(in.get())) << i;
      EXPECT_EQ(GST_BUFFER_DTS(out[i].get()), GST_BUFFER_DTS(in.get())) << i;
      EXPECT_EQ(GST_BUFFER_DURATION(out[i].get()), GST_BUFFER_DURATION(in.get())) << i;
      EXPECT_EQ(GST_BUFFER_OFFSET(out[i].get()), GST_BUFFER_OFFSET(in.get())) << i;
    }
    GstElement* element = gst_harness_find_element(h.get(), "strandfrangi");
    double latencyMs = -1.0;
    g_object_get(element, "latency-ms", &latencyMs, nullptr);
    gst_object_unref(element);
    EXPECT_GT(latencyMs, 0.0);
  }
}

TEST(StrandFrangi, PushesTheHeldFrameBeforeANewSegment) {
  const TestFrame frame = makeFrame(GST_VIDEO_FORMAT_GRAY8, kW, kH, linePattern(true));
  Harness h = harness("strandfrangi");
  gst_harness_set_src_caps_str(h.get(), rawCaps(GST_VIDEO_FORMAT_GRAY8, kW, kH).c_str());
  for (int i : {0, 1}) ASSERT_EQ(gst_harness_push(h.get(), frame.buffer(i)), GST_FLOW_OK);
  EXPECT_EQ(gst_harness_buffers_received(h.get()), 1u);
  while (GstEvent* e = gst_harness_try_pull_event(h.get())) gst_event_unref(e);
  GstSegment segment;
  gst_segment_init(&segment, GST_FORMAT_TIME);
  segment.base = GST_SECOND;
  ASSERT_TRUE(gst_harness_push_event(h.get(), gst_event_new_segment(&segment)));
  // Frame 1 went out in the old segment, before the new segment event.
  EXPECT_EQ(gst_harness_buffers_received(h.get()), 2u);
  GstEvent* e = gst_harness_try_pull_event(h.get());
  ASSERT_NE(e, nullptr);
  EXPECT_EQ(GST_EVENT_TYPE(e), GST_EVENT_SEGMENT);
  gst_event_unref(e);
}

TEST(StrandFrangi, FlushDropsTheFramesInFlight) {
  const TestFrame frame = makeFrame(GST_VIDEO_FORMAT_GRAY8, kW, kH, linePattern(true));
  Harness h = harness("strandfrangi");
  gst_harness_set_src_caps_str(h.get(), rawCaps(GST_VIDEO_FORMAT_GRAY8, kW, kH).c_str());
  ASSERT_EQ(gst_harness_push(h.get(), frame.buffer(0)), GST_FLOW_OK);
  ASSERT_EQ(gst_harness_push(h.get(), frame.buffer(1)), GST_FLOW_OK);
  std::vector<Buffer> before = pullAll(h.get());
  ASSERT_EQ(before.size(), 1u);
  ASSERT_TRUE(gst_harness_push_event(h.get(), gst_event_new_flush_start()));
  ASSERT_TRUE(gst_harness_push_event(h.get(), gst_event_new_flush_stop(TRUE)));
  GstSegment segment;
  gst_segment_init(&segment, GST_FORMAT_TIME);
  ASSERT_TRUE(gst_harness_push_event(h.get(), gst_event_new_segment(&segment)));
  std::vector<Buffer> after;
  for (int i : {5, 6}) ASSERT_EQ(gst_harness_push(h.get(), frame.buffer(i)), GST_FLOW_OK);
  // One frame in flight again: frame 1 was dropped, frame 5 is out.
  after = pullAll(h.get());
  ASSERT_EQ(after.size(), 1u);
  EXPECT_EQ(GST_BUFFER_PTS(after[0].get()), 5 * kFrameDuration);
  ASSERT_TRUE(gst_harness_push_event(h.get(), gst_event_new_eos()));
  after = pullAll(h.get());
  ASSERT_EQ(after.size(), 1u);
  EXPECT_EQ(GST_BUFFER_PTS(after[0].get()), 6 * kFrameDuration);
}

TEST(StrandFrangi, RenegotiatesANewSizeAfterDrainingTheOldOne) {
  Harness h = harness("strandfrangi");
  const TestFrame big = makeFrame(GST_VIDEO_FORMAT_GRAY8, kW, kH, linePattern(true));
  const TestFrame small = makeFrame(GST_VIDEO_FORMAT_BGRx, 96, 64, linePattern(true));
  gst_harness_set_src_caps_str(h.get(), rawCaps(GST_VIDEO_FORMAT_GRAY8, kW, kH).c_str());
  for (int i : {0, 1}) ASSERT_EQ(gst_harness_push(h.get(), big.buffer(i)), GST_FLOW_OK);
  gst_harness_set_src_caps_str(h.get(), rawCaps(GST_VIDEO_FORMAT_BGRx, 96, 64).c_str());
  for (int i : {2, 3}) ASSERT_EQ(gst_harness_push(h.get(), small.buffer(i)), GST_FLOW_OK);
  ASSERT_TRUE(gst_harness_push_event(h.get(), gst_event_new_eos()));
  const std::vector<Buffer> out = pullAll(h.get());
  ASSERT_EQ(out.size(), 4u);
  for (int i = 0; i < 4; ++i) {
    const std::size_t bytes = i < 2 ? kW * kH * 4u : 96u * 64u * 4u;
    EXPECT_EQ(gst_buffer_get_size(out[i].get()), bytes) << i;
    EXPECT_EQ(GST_BUFFER_PTS(out[i].get()), static_cast<GstClockTime>(i) * kFrameDuration) << i;
  }
  EXPECT_NE(outputCaps(h.get()).find("width=(int)96, height=(int)64"), std::string::npos)
      << outputCaps(h.get());
  const Image v = floatImageOf(out[3].get(), 96, 64, 1);
  EXPECT_LE(relativeMaxDiff(v, referenceV(small, frangiParams(Polarity::Bright))),
            tolerance::kFrangiVesselness);
}

TEST(StrandFrangi, OverlayKeepsTheInputFormatAndMarksTheLine) {
  for (GstVideoFormat format : {GST_VIDEO_FORMAT_BGRx, GST_VIDEO_FORMAT_RGB, GST_VIDEO_FORMAT_GRAY8}) {
    SCOPED_TRACE(gst_video_format_to_string(format));
    Harness h = harness("strandfrangi output=overlay");
    gst_harness_set_src_caps_str(h.get(), rawCaps(format, kW, kH).c_str());
    const TestFrame frame = makeFrame(format, kW, kH, linePattern(true));
    const std::vector<Buffer> out = run(h.get(), frame, 1);
    ASSERT_EQ(out.size(), 1u);
    EXPECT_EQ(outputCaps(h.get()).rfind(
                  std::string("video/x-raw, format=(string)") + gst_video_format_to_string(format), 0),
              0u)
        << outputCaps(h.get());
    GstMapInfo map;
    ASSERT_TRUE(gst_buffer_map(out[0].get(), &map, GST_MAP_READ));
    ASSERT_EQ(map.size, frame.bytes.size());
    const int stride = GST_VIDEO_INFO_PLANE_STRIDE(&frame.info, 0);
    const int px = GST_VIDEO_INFO_COMP_PSTRIDE(&frame.info, 0);
    const auto at = [&](const std::uint8_t* d, int x, int y, int c) { return d[y * stride + x * px + c]; };
    const int red = format == GST_VIDEO_FORMAT_BGRx ? 2 : 0;
    // Off the line the picture is the input; on it, red (colour) or
    // brighter (grey) than the input.
    for (int c = 0; c < std::min(px, 3); ++c)
      EXPECT_EQ(at(map.data, 64, 80, c), at(frame.bytes.data(), 64, 80, c));
    EXPECT_GT(at(map.data, 64, 46, red), at(frame.bytes.data(), 64, 46, red));
    if (px > 1) {
      EXPECT_LT(at(map.data, 64, 46, 1), at(frame.bytes.data(), 64, 46, 1));
    }
    gst_buffer_unmap(out[0].get(), &map);
  }
}

TEST(StrandFrangi, DeviceAndParameterErrorsAreElementErrors) {
  for (const char* launch :
       {"strandfrangi backend=opencl device=99", "strandfrangi sigmas=1,x", "strandfrangi sigmas=40"}) {
    SCOPED_TRACE(launch);
    Harness h = harness(launch);
    GstBus* bus = gst_bus_new();
    gst_element_set_bus(h->element, bus);
    gst_harness_set_src_caps_str(h.get(), rawCaps(GST_VIDEO_FORMAT_GRAY8, kW, kH).c_str());
    const TestFrame frame = makeFrame(GST_VIDEO_FORMAT_GRAY8, kW, kH, linePattern(true));
    EXPECT_NE(gst_harness_push(h.get(), frame.buffer(0)), GST_FLOW_OK);
    EXPECT_EQ(gst_harness_buffers_received(h.get()), 0u);
    // Said once, though GstBaseTransform tries the caps again at the buffer.
    const std::vector<std::string> errors = errorsOn(bus);
    ASSERT_EQ(errors.size(), 1u);
    const std::string& error = errors[0];
    const bool device = std::string(launch).find("device=99") != std::string::npos;
    EXPECT_NE(error.find(device ? "opencl" : "sigma"), std::string::npos) << error;
    gst_element_set_bus(h->element, nullptr);
    gst_object_unref(bus);
  }
}

TEST(StrandFrangi, ReadsTheRowStrideOfAVideoMeta) {
  // The GRAY8 frame with rows 160 bytes apart, as a GstVideoMeta says.
  const TestFrame frame = makeFrame(GST_VIDEO_FORMAT_GRAY8, kW, kH, linePattern(true));
  const int stride = 160;
  std::vector<std::uint8_t> padded(static_cast<std::size_t>(stride) * kH, 7);
  for (int y = 0; y < kH; ++y)
    std::copy_n(frame.bytes.data() + y * GST_VIDEO_INFO_PLANE_STRIDE(&frame.info, 0), kW,
                padded.data() + y * stride);
  GstBuffer* buffer = gst_buffer_new_memdup(padded.data(), padded.size());
  gsize offsets[GST_VIDEO_MAX_PLANES] = {0};
  gint strides[GST_VIDEO_MAX_PLANES] = {stride};
  gst_buffer_add_video_meta_full(buffer, GST_VIDEO_FRAME_FLAG_NONE, GST_VIDEO_FORMAT_GRAY8, kW, kH, 1,
                                 offsets, strides);
  Harness h = harness("strandfrangi");
  gst_harness_set_src_caps_str(h.get(), rawCaps(GST_VIDEO_FORMAT_GRAY8, kW, kH).c_str());
  ASSERT_EQ(gst_harness_push(h.get(), buffer), GST_FLOW_OK);
  ASSERT_TRUE(gst_harness_push_event(h.get(), gst_event_new_eos()));
  const std::vector<Buffer> out = pullAll(h.get());
  ASSERT_EQ(out.size(), 1u);
  const Image v = floatImageOf(out[0].get(), kW, kH, 1);
  EXPECT_LE(relativeMaxDiff(v, referenceV(frame, frangiParams(Polarity::Bright))),
            tolerance::kFrangiVesselness);
}

TEST(StrandFrangi, RefusesParameterChangesWhilePlaying) {
  Harness h = harness("strandfrangi sigmas=2");
  GstElement* element = gst_harness_find_element(h.get(), "strandfrangi");
  g_object_set(element, "sigmas", "1,3", nullptr);  // PLAYING: warned about, not taken
  gchar* sigmas = nullptr;
  g_object_get(element, "sigmas", &sigmas, nullptr);
  EXPECT_STREQ(sigmas, "2");
  g_free(sigmas);
  gst_object_unref(element);
}

TEST(StrandFrangi, ABufferSmallerThanItsCapsIsAnElementError) {
  Harness h = harness("strandfrangi");
  GstBus* bus = gst_bus_new();
  gst_element_set_bus(h->element, bus);
  gst_harness_set_src_caps_str(h.get(), rawCaps(GST_VIDEO_FORMAT_GRAY8, kW, kH).c_str());
  EXPECT_EQ(gst_harness_push(h.get(), gst_buffer_new_allocate(nullptr, kW * 10, nullptr)), GST_FLOW_ERROR);
  const std::vector<std::string> errors = errorsOn(bus);
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_NE(errors[0].find("cannot map"), std::string::npos) << errors[0];
  gst_element_set_bus(h->element, nullptr);
  gst_object_unref(bus);
}

// ------------------------------------------------------------------ strandflow

TEST(StrandFlow, VectorsMatchEstimateFlowOnEveryBackend) {
  const float shift = 1.0f;
  const TestFrame f0 = makeFrame(GST_VIDEO_FORMAT_GRAY8, kW, kH, texturePattern(0.0f));
  const TestFrame f1 = makeFrame(GST_VIDEO_FORMAT_GRAY8, kW, kH, texturePattern(shift));
  std::string why;
  auto cpu = makeBackend(BackendKind::Cpu, &why);
  const Image expected = estimateFlow(*cpu, toGreyImage(f0.view()), toGreyImage(f1.view()), FlowParams{});
  for (BackendKind kind : availableBackends()) {
    SCOPED_TRACE(backendName(kind));
    Harness h = harness("strandflow output=vectors backend=" + backendName(kind));
    gst_harness_set_src_caps_str(h.get(), rawCaps(GST_VIDEO_FORMAT_GRAY8, kW, kH).c_str());
    ASSERT_EQ(gst_harness_push(h.get(), f0.buffer(0)), GST_FLOW_OK);
    ASSERT_EQ(gst_harness_push(h.get(), f1.buffer(1)), GST_FLOW_OK);
    ASSERT_TRUE(gst_harness_push_event(h.get(), gst_event_new_eos()));
    const std::vector<Buffer> out = pullAll(h.get());
    ASSERT_EQ(out.size(), 2u);
    EXPECT_EQ(outputCaps(h.get()),
              "video/x-strand-float, format=(string)UV32F, width=(int)128, height=(int)96, "
              "framerate=(fraction)30/1");
    EXPECT_EQ(GST_BUFFER_PTS(out[1].get()), kFrameDuration);
    // The first frame pairs with itself: zero flow.
    EXPECT_LT(strand::test::maxAbs(floatImageOf(out[0].get(), kW, kH, 2)), 1e-6f);
    const Image flow = floatImageOf(out[1].get(), kW, kH, 2);
    double endpoint = 0.0, meanU = 0.0;
    for (int y = 0; y < kH; ++y)
      for (int x = 0; x < kW; ++x) {
        endpoint +=
            std::hypot(flow.at(x, y, 0) - expected.at(x, y, 0), flow.at(x, y, 1) - expected.at(x, y, 1));
        meanU += flow.at(x, y, 0);
      }
    EXPECT_LE(endpoint / (kW * kH), tolerance::kFlowMeanEndpointPx);
    EXPECT_NEAR(meanU / (kW * kH), shift, 0.2);
  }
}

TEST(StrandFlow, WheelIsWhiteWithoutMotionAndRestartsAfterACapsChange) {
  Harness h = harness("strandflow output=wheel");
  gst_harness_set_src_caps_str(h.get(), rawCaps(GST_VIDEO_FORMAT_RGBx, kW, kH).c_str());
  const TestFrame f0 = makeFrame(GST_VIDEO_FORMAT_RGBx, kW, kH, texturePattern(0.0f));
  const TestFrame f1 = makeFrame(GST_VIDEO_FORMAT_RGBx, kW, kH, texturePattern(1.0f));
  const TestFrame g0 = makeFrame(GST_VIDEO_FORMAT_GRAY8, 96, 64, texturePattern(0.0f));
  for (int i : {0, 1}) ASSERT_EQ(gst_harness_push(h.get(), (i ? f1 : f0).buffer(i)), GST_FLOW_OK);
  gst_harness_set_src_caps_str(h.get(), rawCaps(GST_VIDEO_FORMAT_GRAY8, 96, 64).c_str());
  ASSERT_EQ(gst_harness_push(h.get(), g0.buffer(2)), GST_FLOW_OK);
  ASSERT_TRUE(gst_harness_push_event(h.get(), gst_event_new_eos()));
  const std::vector<Buffer> out = pullAll(h.get());
  ASSERT_EQ(out.size(), 3u);
  const auto whiteFraction = [](GstBuffer* b) {
    GstMapInfo map;
    gst_buffer_map(b, &map, GST_MAP_READ);
    std::size_t white = 0;
    for (std::size_t i = 0; i + 3 < map.size; i += 4)
      white += map.data[i] == 255 && map.data[i + 1] == 255 && map.data[i + 2] == 255;
    const double f = static_cast<double>(white) / static_cast<double>(map.size / 4);
    gst_buffer_unmap(b, &map);
    return f;
  };
  EXPECT_EQ(gst_buffer_get_size(out[0].get()), kW * kH * 4u);
  EXPECT_EQ(whiteFraction(out[0].get()), 1.0);  // first frame: no motion
  EXPECT_LT(whiteFraction(out[1].get()), 0.1);  // 1 px to the right
  // After the caps change the first frame pairs with itself again.
  EXPECT_EQ(gst_buffer_get_size(out[2].get()), 96u * 64u * 4u);
  EXPECT_EQ(whiteFraction(out[2].get()), 1.0);
  EXPECT_EQ(gst_harness_query_latency(h.get()), kFrameDuration);
}

TEST(StrandFlow, DeviceErrorIsAnElementError) {
  Harness h = harness("strandflow backend=opencl device=99");
  GstBus* bus = gst_bus_new();
  gst_element_set_bus(h->element, bus);
  gst_harness_set_src_caps_str(h.get(), rawCaps(GST_VIDEO_FORMAT_GRAY8, kW, kH).c_str());
  const TestFrame frame = makeFrame(GST_VIDEO_FORMAT_GRAY8, kW, kH, texturePattern(0.0f));
  EXPECT_NE(gst_harness_push(h.get(), frame.buffer(0)), GST_FLOW_OK);
  const std::vector<std::string> errors = errorsOn(bus);
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_NE(errors[0].find("opencl"), std::string::npos) << errors[0];
  gst_element_set_bus(h->element, nullptr);
  gst_object_unref(bus);
}

// ------------------------------------------- gst-launch-1.0 and gst-inspect-1.0

std::filesystem::path tmpDir(const std::string& name) {
  const auto dir = std::filesystem::path(STRAND_GST_TEST_TMP_DIR) / name;
  std::filesystem::create_directories(dir);
  return dir;
}

TEST(GstLaunch, VideotestsrcThroughEachElementOnEachBackend) {
  if (std::string(STRAND_GST_LAUNCH).empty()) GTEST_SKIP() << "gst-launch-1.0 not found (gstreamer1.0-tools)";
  for (BackendKind kind : availableBackends()) {
    for (const std::string element : {"strandfrangi", "strandfrangi output=overlay", "strandflow"}) {
      SCOPED_TRACE(backendName(kind) + " " + element);
      const std::string command =
          std::string(STRAND_GST_LAUNCH) +
          " -q videotestsrc num-buffers=10 ! video/x-raw,format=GRAY8,width=128,height=96 ! " + element +
          " backend=" + backendName(kind) + " ! fakesink";
      const auto r = strand::test::runCommand(command, tmpDir("launch"));
      EXPECT_EQ(r.code, 0) << command << "\n" << r.out << r.err;
    }
  }
}

TEST(GstLaunch, AMissingDeviceEndsWithAnErrorMessage) {
  if (std::string(STRAND_GST_LAUNCH).empty()) GTEST_SKIP() << "gst-launch-1.0 not found (gstreamer1.0-tools)";
  const std::string command = std::string(STRAND_GST_LAUNCH) +
                              " videotestsrc num-buffers=3 ! video/x-raw,format=GRAY8,width=128,height=96 ! "
                              "strandfrangi backend=opencl device=99 ! fakesink";
  const auto r = strand::test::runCommand(command, tmpDir("launch-error"));
  EXPECT_EQ(r.code, 1) << r.out << r.err;
  EXPECT_NE((r.out + r.err).find("ERROR: from element"), std::string::npos) << r.out << r.err;
  EXPECT_NE((r.out + r.err).find("opencl"), std::string::npos) << r.out << r.err;
}

TEST(GstInspect, ListsTheElementsWithTheirProperties) {
  if (std::string(STRAND_GST_INSPECT).empty())
    GTEST_SKIP() << "gst-inspect-1.0 not found (gstreamer1.0-tools)";
  const auto plugin =
      strand::test::runCommand(std::string(STRAND_GST_INSPECT) + " strand", tmpDir("inspect"));
  ASSERT_EQ(plugin.code, 0) << plugin.out << plugin.err;
  EXPECT_NE(plugin.out.find("strandfrangi"), std::string::npos) << plugin.out;
  EXPECT_NE(plugin.out.find("strandflow"), std::string::npos) << plugin.out;
  const std::vector<std::pair<std::string, std::vector<std::string>>> elements = {
      {"strandfrangi",
       {"backend", "device", "sigmas", "polarity", "c ", "blur", "blur-sigma", "output", "frames-in-flight",
        "latency-ms", "GRAY32F", "GRAY16_LE", "Structureness sensitivity"}},
      {"strandflow",
       {"backend", "device", "alpha", "gamma", "eta", "levels", "iterations", "sor-iterations", "output",
        "frames-in-flight", "UV32F", "Middlebury"}}};
  for (const auto& [element, words] : elements) {
    const auto r =
        strand::test::runCommand(std::string(STRAND_GST_INSPECT) + " " + element, tmpDir("inspect"));
    ASSERT_EQ(r.code, 0) << r.out << r.err;
    for (const auto& w : words) EXPECT_NE(r.out.find(w), std::string::npos) << element << " lacks " << w;
  }
}

}  // namespace
}  // namespace strand::gst::test
