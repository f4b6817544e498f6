// strand_thread_tracker_bench: the stereo thread tracker's speed
// (tracking/thread_tracker.hpp) on the generator's pulled thread, one JSON
// object per backend on stdout:
//   - "tracking_step": the tracking step given the segmented fields
//     (prediction, iteration, loss rule; ThreadTracker::track), median ms;
//   - "pipeline": the whole stereo pipeline from two grey images
//     (segmentation of both views through the engine's Pipeline, on the
//     window around the predicted curve, then the step; ThreadTracker::process),
//     frames per second and median ms per stage.
// The frames are rendered before the timing. docs/thread-tracking.md, "Speed".
//
//   strand_thread_tracker_bench [--size 640x480] [--frames 30] [--backends cpu,vulkan,opencl] [--full-frame]
#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "strand/device.hpp"
#include "strand/error.hpp"
#include "strand/eval/synthetic_thread.hpp"
#include "strand/io/convert.hpp"
#include "strand/tracking/thread_tracker.hpp"

using namespace strand;

namespace {

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

struct Pair {
  Image left, right;
};

}  // namespace

int main(int argc, char** argv) {
  CLI::App app("thread tracker speed: the tracking step and the whole stereo pipeline");
  std::string size = "640x480", backends = "cpu,vulkan,opencl";
  int frames = 30;
  bool fullFrame = false;
  double diameter = 0.8;
  app.add_option("--size", size, "image size WxH");
  app.add_option("--frames", frames, "frames tracked (after one initialisation frame)");
  app.add_option("--backends", backends, "comma-separated backends");
  app.add_option("--diameter", diameter, "thread diameter in mm");
  app.add_flag("--full-frame", fullFrame, "segment the whole frame every frame");
  CLI11_PARSE(app, argc, argv);
  try {
    eval::ThreadSceneOptions so;
    const auto x = size.find('x');
    so.width = std::stoi(size.substr(0, x));
    so.height = std::stoi(size.substr(x + 1));
    so.diameterMm = diameter;
    const eval::ThreadScene scene(eval::ThreadCase::Pulled, so);
    std::vector<Pair> pairs;
    for (int f = 0; f <= frames; ++f) {
      const eval::StereoPicture p = scene.render(f);
      pairs.push_back({io::toGrey(p.left), io::toGrey(p.right)});
    }
    std::stringstream list(backends);
    for (std::string name; std::getline(list, name, ',');) {
      DeviceRequest request;
      request.backend = name;
      std::unique_ptr<Backend> backend;
      try {
        backend = createBackend(request);
      } catch (const Error& e) {
        std::fprintf(stderr, "%s: skipped: %s\n", name.c_str(), e.what());
        continue;
      }
      tracking::ThreadTrackerOptions options;
      options.fullFrame = fullFrame;
      // The tracking step alone, on fields segmented beforehand.
      tracking::StereoSegmenter segmenter(*backend, options.frangi, options.blur);
      std::vector<tracking::StereoFields> fields;
      for (const Pair& p : pairs) fields.push_back(segmenter.segment(p.left, p.right));
      tracking::ThreadTracker stepTracker(*backend, scene.rig(), options);
      std::vector<double> stepMs;
      int stepLost = 0;
      for (int f = 0; f <= frames; ++f) {
        const auto t0 = std::chrono::steady_clock::now();
        const tracking::ThreadTrackFrame r = stepTracker.track(f, fields[static_cast<std::size_t>(f)].left,
                                                               fields[static_cast<std::size_t>(f)].right);
        const double ms =
            std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
        if (f > 0) stepMs.push_back(ms);  // frame 0 initialises
        stepLost += r.ok ? 0 : 1;
      }
      // The whole pipeline.
      tracking::ThreadTracker tracker(*backend, scene.rig(), options);
      std::map<std::string, std::vector<double>> stageMs;
      int lost = 0, windowed = 0;
      tracker.process(0, pairs[0].left, pairs[0].right);  // initialisation, not timed
      const auto t0 = std::chrono::steady_clock::now();
      for (int f = 1; f <= frames; ++f) {
        const tracking::ThreadTrackFrame r = tracker.process(f, pairs[static_cast<std::size_t>(f)].left,
                                                             pairs[static_cast<std::size_t>(f)].right);
        for (const auto& [stage, ms] : r.ms) stageMs[stage].push_back(ms);
        lost += r.ok ? 0 : 1;
        windowed += r.fullFrame ? 0 : 1;
      }
      const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      nlohmann::ordered_json j;
      j["bench"] = "track-thread";
      j["backend"] = name;
      j["device"] = backend->info().name;
      j["width"] = so.width;
      j["height"] = so.height;
      j["frames"] = frames;
      j["tracking_step"] = {{"median_ms", median(stepMs)}, {"lost", stepLost}};
      nlohmann::ordered_json ms = nlohmann::ordered_json::object();
      for (const auto& [stage, v] : stageMs) ms[stage] = median(v);
      j["pipeline"] = {{"fps", frames / seconds},
                       {"median_ms", ms},
                       {"lost", lost},
                       {"windowed_frames", windowed},
                       {"full_frame_option", fullFrame}};
      std::printf("%s\n", j.dump().c_str());
      std::fflush(stdout);
    }
  } catch (const Error& e) {
    std::fprintf(stderr, "strand_thread_tracker_bench: %s\n", e.what());
    return 2;
  }
  return 0;
}
