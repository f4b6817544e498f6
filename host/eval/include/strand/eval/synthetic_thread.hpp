// Stereo pairs of suture threads of known 3-D shape (Jackson 2016, section
// 3.7, as synthetic data): the threads of a case (synthetic_thread_cases.hpp)
// seen through a calibrated, verged stereo rig over a tissue-like textured
// plane, the thread darker than the tissue, with its diameter in mm, then
// blurred and noisy. The ground truth of every frame is one JSON object
// (`strand synth-thread` writes them as truth.jsonl).
#pragma once

#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "strand/eval/synthetic_thread_cases.hpp"
#include "strand/geometry/camera.hpp"
#include "strand/io/json.hpp"
#include "strand/tracking/thread_curve.hpp"

namespace strand::eval {

struct ThreadSceneOptions {
  int width = 640, height = 480;
  double fps = 30.0;
  std::uint32_t seed = 1;    // texture and noise
  double diameterMm = 0.8;   // the thread's
  double blurSigmaPx = 0.7;  // Gaussian, after drawing
  double noiseSigma = 2.0;   // grey levels, Gaussian, per frame and view
  double threadGrey = 35.0;  // the thread's grey level (tissue: about 110-210)
  // Throws InvalidArgument naming the option that is out of range (sizes:
  // 16..8192 px, the height between half and twice the width).
  void validate() const;
};

// The synthetic rig for an image size: focal length 1.35 x width px, the
// principal point at the centre, mild barrel distortion, a 30 mm baseline
// and the right camera turned towards the scene centre (kSceneCentre);
// E, F and the rectification (R1, R2, P1, P2, Q) filled in.
geometry::StereoRig makeThreadRig(int width, int height);

struct StereoPicture {
  cv::Mat left, right;  // 8-bit, one channel
};

class ThreadScene {
 public:
  ThreadScene(ThreadCase c, ThreadSceneOptions options);

  ThreadCase threadCase() const { return case_; }
  const ThreadSceneOptions& options() const { return options_; }
  const geometry::StereoRig& rig() const { return rig_; }
  double timeOf(int frame) const { return frame / options_.fps; }

  // The threads at a frame (left camera frame, mm).
  std::vector<tracking::ThreadCurve> threads(int frame) const;
  // The stereo pair of a frame.
  StereoPicture render(int frame) const;
  StereoPicture render(int frame, const std::vector<tracking::ThreadCurve>& threads) const;
  // {"frame", "time_s", "case", "threads": [{"length_mm", "diameter_mm",
  // "points_mm" (every 1 mm, ends included), "control_points_mm", "knots"}]}.
  io::Json truth(int frame) const;
  io::Json truth(int frame, const std::vector<tracking::ThreadCurve>& threads) const;

 private:
  cv::Mat renderView(int frame, int view, const std::vector<tracking::ThreadCurve>& threads) const;

  ThreadCase case_;
  ThreadSceneOptions options_;
  geometry::StereoRig rig_;
  cv::Mat tissue_[2];  // CV_32F: the textured plane as each camera sees it
  bool static_ = false;
  std::vector<tracking::ThreadCurve> staticThreads_;
};

}  // namespace strand::eval
