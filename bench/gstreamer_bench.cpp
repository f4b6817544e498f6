// strand_gst_bench: strandfrangi inside a GStreamer pipeline
// (appsrc ! strandfrangi ! appsink) next to the direct C++ Pipeline on the
// same frames and parameters, both with two frames in flight; prints JSON
// with frames/s, process CPU time per frame, the overheads in percent and
// the latencies
// (docs/embedding.md, "GStreamer"). Runs alternate C++ / GStreamer --repeats
// times and report the median of each, so load drift hits both alike.
#include <sys/resource.h>

#include <gst/app/gstappsink.h>
#include <gst/app/gstappsrc.h>
#include <gst/gst.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <deque>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "strand/device.hpp"
#include "strand/error.hpp"
#include "strand/eval/machine_info.hpp"
#include "strand/frangi.hpp"
#include "strand/image_view.hpp"
#include "strand/pipeline.hpp"

namespace {

using Json = nlohmann::ordered_json;
using Clock = std::chrono::steady_clock;

struct Args {
  int width = 640, height = 480, frames = 200, repeats = 3;
  std::string backend = "cpu";
  std::string sigmas = "2";
};

// Distinct GRAY8 frames, cycled: three bright ridges on a dark ground that
// move one pixel a frame.
std::vector<std::vector<std::uint8_t>> makeFrames(int width, int height, int count) {
  std::vector<std::vector<std::uint8_t>> frames(count,
                                                std::vector<std::uint8_t>(std::size_t(width) * height));
  for (int k = 0; k < count; ++k)
    for (int y = 0; y < height; ++y)
      for (int x = 0; x < width; ++x) {
        float g = 0.1f;
        for (int r = 0; r < 3; ++r) {
          const float d =
              std::fabs(0.3f * (r + 1) * x - y + 60.0f * r + 40.0f + k) / std::hypot(0.3f * (r + 1), 1.0f);
          g += 0.7f * std::exp(-d * d / 4.5f);
        }
        frames[k][std::size_t(y) * width + x] =
            static_cast<std::uint8_t>(std::lround(255.0f * std::min(g, 1.0f)));
      }
  return frames;
}

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

double percentile90(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(0.9 * static_cast<double>(v.size())))];
}

double ms(Clock::duration d) {
  return std::chrono::duration<double, std::milli>(d).count();
}

// CPU time of the whole process (every thread: the engine's pool, GStreamer's
// streaming threads), ms. Unlike wall time it does not depend on how many
// threads the scheduler of a loaded machine lets run.
double processCpuMs() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  const auto toMs = [](const timeval& t) { return t.tv_sec * 1e3 + t.tv_usec / 1e3; };
  return toMs(u.ru_utime) + toMs(u.ru_stime);
}

std::vector<float> parseSigmas(const std::string& text) {
  std::vector<float> out;
  std::size_t start = 0;
  while (start <= text.size()) {
    const std::size_t comma = std::min(text.find(',', start), text.size());
    out.push_back(std::stof(text.substr(start, comma - start)));
    start = comma + 1;
  }
  return out;
}

struct PathRun {
  double fps = 0;
  double latencyMedianMs = 0;  // frame in to its result out, wall clock
  double latencyP90Ms = 0;
  double elementLatencyMedianMs = 0;  // GStreamer only: the element's latency-median-ms
  double cpuMsPerFrame = 0;           // process CPU time per frame
};

// The direct C++ pipeline: submit frame t, collect frame t-1.
PathRun runCpp(strand::Backend& backend, const Args& a,
               const std::vector<std::vector<std::uint8_t>>& frames) {
  strand::FrangiParams params;
  params.sigmas = parseSigmas(a.sigmas);
  params.cAuto = true;
  strand::PipelineOptions options;
  options.framesInFlight = 2;
  options.warmupFrames = 0;
  options.readback = {"vesselness"};
  strand::Pipeline pipeline(backend, a.width, a.height, options);
  pipeline.add(strand::makeFrangiStage(params));
  std::deque<std::pair<std::uint64_t, Clock::time_point>> pending;
  std::vector<double> latency;
  const auto collect = [&] {
    const strand::FrameResult r = pipeline.wait(pending.front().first);
    if (r.outputs.at("vesselness").empty()) throw std::runtime_error("empty result");
    latency.push_back(ms(Clock::now() - pending.front().second));
    pending.pop_front();
  };
  const auto t0 = Clock::now();
  const double cpu0 = processCpuMs();
  for (int i = 0; i < a.frames; ++i) {
    strand::ImageView view;
    view.data = frames[i % frames.size()].data();
    view.width = a.width;
    view.height = a.height;
    view.type = strand::PixelType::U8;
    view.layout = strand::PixelLayout::Grey;
    const auto in = Clock::now();
    pending.emplace_back(pipeline.submit(view), in);
    if (pending.size() == 2) collect();
  }
  while (!pending.empty()) collect();
  PathRun r;
  r.fps = a.frames / (ms(Clock::now() - t0) / 1000.0);
  r.cpuMsPerFrame = (processCpuMs() - cpu0) / a.frames;
  r.latencyMedianMs = median(latency);
  r.latencyP90Ms = percentile90(latency);
  return r;
}

struct GstObjectUnref {
  void operator()(gpointer p) const { gst_object_unref(p); }
};

// appsrc ! strandfrangi ! appsink with the same frames, wrapped without a copy.
PathRun runGst(const Args& a, const std::vector<std::vector<std::uint8_t>>& frames,
               GstClockTime* latencyQuery) {
  const std::size_t frameBytes = std::size_t(a.width) * a.height;
  const std::string launch =
      "appsrc name=src format=time block=true max-bytes=" + std::to_string(frameBytes) +
      " caps=video/x-raw,format=GRAY8,width=" + std::to_string(a.width) +
      ",height=" + std::to_string(a.height) +
      ",framerate=30/1 ! strandfrangi name=frangi backend=" + a.backend + " sigmas=" + a.sigmas +
      " ! appsink name=sink sync=false max-buffers=4";
  GError* error = nullptr;
  std::unique_ptr<GstElement, GstObjectUnref> pipeline(gst_parse_launch(launch.c_str(), &error));
  if (!pipeline || error)
    throw std::runtime_error("gst_parse_launch: " + std::string(error ? error->message : "?"));
  std::unique_ptr<GstElement, GstObjectUnref> src(gst_bin_get_by_name(GST_BIN(pipeline.get()), "src"));
  std::unique_ptr<GstElement, GstObjectUnref> sink(gst_bin_get_by_name(GST_BIN(pipeline.get()), "sink"));
  std::unique_ptr<GstElement, GstObjectUnref> frangi(gst_bin_get_by_name(GST_BIN(pipeline.get()), "frangi"));
  gst_element_set_state(pipeline.get(), GST_STATE_PLAYING);
  std::vector<Clock::time_point> pushed(a.frames);
  const auto t0 = Clock::now();
  const double cpu0 = processCpuMs();
  std::thread pusher([&] {
    for (int i = 0; i < a.frames; ++i) {
      auto& f = frames[i % frames.size()];
      GstBuffer* b =
          gst_buffer_new_wrapped_full(GST_MEMORY_FLAG_READONLY, const_cast<std::uint8_t*>(f.data()), f.size(),
                                      0, f.size(), nullptr, nullptr);
      GST_BUFFER_PTS(b) = static_cast<GstClockTime>(i) * GST_SECOND / 30;
      GST_BUFFER_DURATION(b) = GST_SECOND / 30;
      pushed[i] = Clock::now();
      if (gst_app_src_push_buffer(GST_APP_SRC(src.get()), b) != GST_FLOW_OK) break;
    }
    gst_app_src_end_of_stream(GST_APP_SRC(src.get()));
  });
  std::vector<double> latency;
  for (int i = 0; i < a.frames; ++i) {
    GstSample* s = gst_app_sink_pull_sample(GST_APP_SINK(sink.get()));
    if (!s) break;
    const GstClockTime pts = GST_BUFFER_PTS(gst_sample_get_buffer(s));
    const auto index = static_cast<std::size_t>(gst_util_uint64_scale_round(pts, 30, GST_SECOND));
    latency.push_back(ms(Clock::now() - pushed.at(index)));
    gst_sample_unref(s);
  }
  const auto t1 = Clock::now();
  pusher.join();
  const double cpu1 = processCpuMs();
  // What strandfrangi adds over its (non-live) source, asked at its src pad:
  // a non-live pipeline as a whole reports 0.
  GstQuery* q = gst_query_new_latency();
  *latencyQuery = GST_CLOCK_TIME_NONE;
  GstPad* pad = gst_element_get_static_pad(frangi.get(), "src");
  if (gst_pad_query(pad, q)) gst_query_parse_latency(q, nullptr, latencyQuery, nullptr);
  gst_object_unref(pad);
  gst_query_unref(q);
  PathRun r;
  g_object_get(frangi.get(), "latency-median-ms", &r.elementLatencyMedianMs, nullptr);
  gst_element_set_state(pipeline.get(), GST_STATE_NULL);
  if (static_cast<int>(latency.size()) != a.frames)
    throw std::runtime_error("the GStreamer pipeline put out " + std::to_string(latency.size()) + " of " +
                             std::to_string(a.frames) + " frames (GST_DEBUG=strand:4 for why)");
  r.fps = a.frames / (ms(t1 - t0) / 1000.0);
  r.cpuMsPerFrame = (cpu1 - cpu0) / a.frames;
  r.latencyMedianMs = median(latency);
  r.latencyP90Ms = percentile90(latency);
  return r;
}

Json toJson(const PathRun& r, bool gst) {
  Json j = {{"fps", r.fps},
            {"cpu_ms_per_frame", r.cpuMsPerFrame},
            {"latency_median_ms", r.latencyMedianMs},
            {"latency_p90_ms", r.latencyP90Ms}};
  if (gst) j["element_latency_median_ms"] = r.elementLatencyMedianMs;
  return j;
}

}  // namespace

int main(int argc, char** argv) {
  // The plugin and a registry in the build tree unless the caller says otherwise.
  setenv("GST_PLUGIN_PATH", STRAND_GST_PLUGIN_DIR, 0);
  setenv("GST_REGISTRY", STRAND_GST_PLUGIN_DIR "/registry.bin", 0);
  gst_init(&argc, &argv);
  CLI::App app{"strandfrangi in appsrc ! strandfrangi ! appsink vs the direct C++ Pipeline; prints JSON"};
  Args a;
  app.add_option("--width", a.width, "frame width")->check(CLI::PositiveNumber);
  app.add_option("--height", a.height, "frame height")->check(CLI::PositiveNumber);
  app.add_option("--frames", a.frames, "frames per run")->check(CLI::PositiveNumber);
  app.add_option("--repeats", a.repeats, "alternating C++ / GStreamer runs")->check(CLI::PositiveNumber);
  app.add_option("--backend", a.backend, "cpu | vulkan | opencl");
  app.add_option("--sigmas", a.sigmas, "Frangi scales, comma-separated");
  CLI11_PARSE(app, argc, argv);
  try {
    if (!gst_element_factory_find("strandfrangi"))
      throw std::runtime_error(
          "strandfrangi not found: set GST_PLUGIN_PATH to the build's gstreamer folder (" +
          std::string(STRAND_GST_PLUGIN_DIR) + ")");
    strand::DeviceRequest request;
    request.backend = a.backend;
    auto backend = strand::createBackend(request);
    const auto frames = makeFrames(a.width, a.height, 30);
    // One untimed run each: device programs, caches and the plugin loaded.
    Args warm = a;
    warm.frames = 5;
    GstClockTime latencyQuery = 0;
    runCpp(*backend, warm, frames);
    runGst(warm, frames, &latencyQuery);
    std::vector<PathRun> cpp, gst;
    for (int r = 0; r < a.repeats; ++r) {
      cpp.push_back(runCpp(*backend, a, frames));
      gst.push_back(runGst(a, frames, &latencyQuery));
    }
    const auto pick = [](const std::vector<PathRun>& runs) {
      std::vector<double> fps;
      for (const auto& r : runs) fps.push_back(r.fps);
      const double m = median(fps);
      return *std::find_if(runs.begin(), runs.end(), [m](const PathRun& r) { return r.fps == m; });
    };
    const PathRun c = pick(cpp), g = pick(gst);
    Json runs = Json::array();
    std::vector<double> cppCpu, gstCpu;
    for (int r = 0; r < a.repeats; ++r) {
      runs.push_back({{"cpp_fps", cpp[r].fps},
                      {"gstreamer_fps", gst[r].fps},
                      {"cpp_cpu_ms_per_frame", cpp[r].cpuMsPerFrame},
                      {"gstreamer_cpu_ms_per_frame", gst[r].cpuMsPerFrame}});
      cppCpu.push_back(cpp[r].cpuMsPerFrame);
      gstCpu.push_back(gst[r].cpuMsPerFrame);
    }
    Json j = {{"bench", "gstreamer_overhead"},
              {"element", "strandfrangi"},
              {"backend", a.backend},
              {"device", backend->info().name},
              {"width", a.width},
              {"height", a.height},
              {"frames", a.frames},
              {"repeats", a.repeats},
              {"sigmas", a.sigmas},
              {"c", "auto"},
              {"frames_in_flight", 2},
              {"cpp", toJson(c, false)},
              {"gstreamer", toJson(g, true)},
              {"throughput_overhead_percent", 100.0 * (1.0 - g.fps / c.fps)},
              {"cpu_time_overhead_percent", 100.0 * (median(gstCpu) / median(cppCpu) - 1.0)},
              {"added_latency_frames", 1},
              {"latency_query_ms", GST_CLOCK_TIME_IS_VALID(latencyQuery) ? latencyQuery / 1e6 : -1.0},
              {"runs", runs},
              {"load_average", strand::eval::loadAverage()},
              {"cpu", strand::eval::cpuModel()}};
    std::printf("%s\n", j.dump(2).c_str());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "strand_gst_bench: %s\n", e.what());
    return 1;
  }
  return 0;
}
