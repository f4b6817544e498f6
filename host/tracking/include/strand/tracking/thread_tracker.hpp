// The stereo suture-thread tracker over time (Jackson 2016, sections
// 3.5-3.6, with the velocity model the thesis names as future work and a
// loss rule). Per frame:
//   1. predict the curve: its control points move by a velocity filtered
//      over time (ThreadVelocityModel), or stay (velocity off);
//   2. segment both views (StereoSegmenter, the engine's Pipeline on the
//      caller's backend): only a window around the predicted curve's
//      projection once the thread is tracked, the whole frame when it is
//      not (or with fullFrame);
//   3. iterate the curve onto the thread (thread_iteration.hpp);
//   4. check the loss rule (ThreadLossRule); when lost, re-initialise on the
//      whole frame (thread_initialisation.hpp) and iterate again.
//
//   tracking::ThreadTracker tracker(backend, rig, options);
//   while (auto pair = stereo->next())
//     ThreadTrackFrame f = tracker.process(pair->index, pair->leftGrey(), pair->rightGrey());
#pragma once

#include <array>
#include <map>
#include <optional>
#include <string>

#include "strand/backend.hpp"
#include "strand/geometry/camera.hpp"
#include "strand/tracking/stereo_segmenter.hpp"
#include "strand/tracking/thread_curve.hpp"
#include "strand/tracking/thread_initialisation.hpp"
#include "strand/tracking/thread_iteration.hpp"
#include "strand/tracking/thread_velocity.hpp"

namespace strand::tracking {

// When a frame's curve has lost the thread. Each test compares the frame's
// residual (thread_iteration.hpp, ViewResidual) in either view with a bound
// or with the reference taken where the curve was (re-)initialised.
struct ThreadLossRule {
  double minRidgeFraction = 0.6;  // share of samples that see a ridge (on the thread: > 0.9)
  double maxResidualPx = 1.5;     // RMS distance to the ridge centre (on the thread: about 0.5)
  // The energy (mean dE, < 0) must keep at least this share of the
  // reference's: a curve off the thread sees weak or crossing ridges.
  double minEnergyRatio = 0.4;
  double maxLengthJump = 0.25;  // |length / previous length - 1|
  // A re-initialisation after a loss is kept only if its residual is at
  // most this many times the one the thread had at its own initialisation
  // (the growth also finds chains on the tissue's texture, which the
  // energy, relative to each frame's V, does not tell from a thread).
  double maxReinitialisedResidualRatio = 3.0;
  void validate() const;
};

struct ThreadTrackerOptions {
  FrangiParams frangi;             // dark polarity, sigmas 1 and 1.5 px, c = auto by default
  std::optional<BlurParams> blur;  // the directional blur of V' before the iteration
  ThreadInitialisationOptions initialisation;
  ThreadIterationOptions iteration;
  std::optional<Eigen::Vector2i> seed;  // the left seed of the first initialisation; automatic otherwise
  bool velocity = true;                 // the constant-velocity prediction; off: the previous frame's curve
  ThreadVelocityOptions velocityModel;
  bool fullFrame = false;  // segment the whole frame every frame
  // The window around the predicted curve's projection: its bounding box
  // grown by this margin (plus the predicted motion), in steps of windowStepPx.
  double windowMarginPx = 16.0;
  int windowStepPx = 32;
  ThreadLossRule loss;
  ThreadTrackerOptions();
  void validate() const;
};

struct ThreadTrackFrame {
  int frame = -1;
  bool ok = false;                   // a curve that passes the loss rule
  bool initialised = false;          // this frame's curve comes from a (re-)initialisation
  std::string reason;                // why the frame is not ok (empty when ok)
  std::optional<ThreadCurve> curve;  // the frame's curve, also when not ok (if there is one)
  int iterations = 0;
  std::array<ViewResidual, 2> views;  // left, right
  bool fullFrame = true;              // segmented on the whole frame
  PixelWindow leftWindow, rightWindow;
  // Wall time per stage: predict, segment, initialise, iterate, total.
  std::map<std::string, double> ms;
};

class ThreadTracker {
 public:
  // The rig's image size is the size every frame must have.
  ThreadTracker(Backend& backend, geometry::StereoRig rig, ThreadTrackerOptions options = {});

  // One stereo frame (1-channel grey images of the rig's size). Frame
  // numbers must increase; a gap (a dropped frame) scales the predicted
  // motion. Throws InvalidImage for images of another size; a thread that
  // cannot be found is a frame with ok false, not an error (the first
  // frame's user seed excepted: a seed outside the image or on no ridge is
  // InvalidArgument).
  ThreadTrackFrame process(int frame, const Image& leftGrey, const Image& rightGrey);

  // The tracking step alone on fields already segmented on the whole
  // frame (V', 2 channels, the rig's size): prediction, iteration, loss
  // rule, re-initialisation.
  ThreadTrackFrame track(int frame, const Image& leftField, const Image& rightField);

  bool tracking() const { return curve_.has_value(); }
  const ThreadTrackerOptions& options() const { return options_; }
  const geometry::StereoRig& rig() const { return rig_; }

 private:
  struct Reference {
    std::array<double, 2> cutoff{}, energy{}, residualPx{};
  };
  ThreadCurve predicted(int frame) const;
  std::pair<PixelWindow, PixelWindow> windowsFor(const ThreadCurve& curve, int frame) const;
  // The iteration from `start` and the loss rule; sets f.curve, views, reason.
  bool iterateAndCheck(ThreadTrackFrame& f, const ThreadCurve& start, const Image& left, const Image& right,
                       const std::optional<double>& previousLength);
  bool initialise(ThreadTrackFrame& f, const Image& left, const Image& right);
  // After a failed iteration: initialise on the fields, keeping why it was lost in f.reason.
  bool reinitialise(ThreadTrackFrame& f, const Image& left, const Image& right);
  // Keeps the curve (ok) or drops it, and closes the frame's record.
  void conclude(ThreadTrackFrame& f, bool ok);
  void accept(const ThreadTrackFrame& f);
  void lose();

  StereoSegmenter segmenter_;
  geometry::StereoRig rig_;
  ThreadTrackerOptions options_;
  int width_ = 0, height_ = 0;
  std::optional<ThreadCurve> curve_;  // the last frame's accepted curve
  int curveFrame_ = -1;
  ThreadVelocityModel velocity_;
  std::optional<Reference> reference_;
  bool firstInitialisation_ = true;
};

}  // namespace strand::tracking
