// The generated insertion the needle tracker tests share: 160x160, 15 fps,
// 45 frames of the default scene, with its feedback stream and truth.
#pragma once

#include <opencv2/core.hpp>

#include <vector>

#include "strand/eval/needle_eval.hpp"
#include "strand/eval/synthetic_ultrasound.hpp"
#include "strand/tracking/needle/kinematics_io.hpp"

namespace strand::test {

constexpr int kNeedleFrames = 45;
constexpr double kNeedleFps = 15.0;

struct NeedleSequence {
  eval::NeedleScene scene;
  std::vector<cv::Mat> frames;
  std::vector<tracking::needle::FeedbackSample> feedback;
  std::vector<eval::NeedleTruthRecord> truth;
};

// Rendered once per test binary.
inline const NeedleSequence& needleSequence() {
  static const NeedleSequence s = [] {
    eval::NeedleSceneOptions o;
    o.width = o.height = 160;
    o.fps = kNeedleFps;
    NeedleSequence q{eval::NeedleScene(o), {}, {}, {}};
    for (int f = 0; f < kNeedleFrames; ++f) {
      q.frames.push_back(q.scene.render(f));
      const eval::NeedleFrameTruth t = q.scene.truth(f);
      q.truth.push_back({f, t.tip, t.angleDeg});
    }
    q.feedback = q.scene.feedbackStream((kNeedleFrames - 1) / kNeedleFps + 0.1);
    return q;
  }();
  return s;
}

}  // namespace strand::test
