// The shapes of the stereo thread scenes (synthetic_thread.hpp) over time:
// the experiments of Jackson 2016, section 3.7, as threads of known shape.
// Every thread is a thread model (tracking::ThreadCurve) fitted to dense
// samples of an analytic shape, in mm in the left camera's frame of the
// synthetic rig: the working point is kSceneCentre, 250 mm in front of the
// left camera, between the two cameras; a tissue plane lies at depth
// kTissueDepthMm behind it.
//
//   pattern, pattern+15x, ...  the calibrated pattern of Eq. 3.20 (the thesis
//                              gives it in cm: centre (95, 85) mm, radius 50 mm,
//                              theta in [-pi/4, pi], 250.9 mm long), centred on
//                              the scene centre and tilted about the camera's x
//                              or y axis as in Table 3.2; static.
//   figure8                    a 107 mm thread (Table 3.1) with one end fixed and
//                              the other moving on a figure-8 (lemniscate of
//                              Gerono, 40 x 20 mm) at a constant 11.3 mm/s.
//   pulled                     a thread pulled through a fixed point: its free
//                              end moves away from (later back towards) the
//                              point at 9.7 mm/s and the visible length changes
//                              at 9.7 mm/s, between 40 and 110 mm.
//   crossing                   two threads crossing, the upper one 3 mm nearer
//                              the cameras, turning about the crossing at 4 deg/s.
//   knot                       a thread with an overhand (trefoil) knot that
//                              tightens at 0.5 mm/s of knot radius, 3 mm to 1.5 mm.
#pragma once

#include <Eigen/Core>
#include <string>
#include <string_view>
#include <vector>

#include "strand/tracking/thread_curve.hpp"

namespace strand::eval {

enum class ThreadCase {
  Pattern,
  PatternPlus15X,
  PatternMinus15X,
  PatternPlus15Y,
  PatternMinus15Y,
  Figure8,
  Pulled,
  Crossing,
  Knot,
};

inline constexpr double kRigBaselineMm = 30.0;
inline constexpr double kWorkingDepthMm = 250.0;
inline constexpr double kTissueDepthMm = 290.0;
inline const Eigen::Vector3d kSceneCentre{kRigBaselineMm / 2, 0.0, kWorkingDepthMm};

inline constexpr double kFigure8SpeedMmPerS = 11.3;  // Table 3.1's stage
inline constexpr double kPullSpeedMmPerS = 9.7;      // section 3.7.3
inline constexpr double kFigure8ThreadMm = 107.0;    // Table 3.1's first thread

// "pattern", "pattern+15x", "pattern-15x", "pattern+15y", "pattern-15y",
// "figure8", "pulled", "crossing", "knot".
const std::vector<std::string>& threadCaseNames();
const char* toString(ThreadCase c);
// InvalidArgument naming the accepted cases for anything else.
ThreadCase parseThreadCase(std::string_view name);

// a(theta) of Eq. 3.20 in mm, in the pattern's plane.
Eigen::Vector2d calibrationPatternPoint(double theta);
// The centre of the pattern's bounding box: the point placed at kSceneCentre.
Eigen::Vector2d calibrationPatternCentre();

// The threads of the case at time t (s): one for most cases, two for
// "crossing". Every thread's first end is its fixed end where it has one
// (figure8: the fixed end; pulled: the point it is pulled through).
std::vector<tracking::ThreadCurve> threadCaseShapes(ThreadCase c, double timeS);

// The moving end of "figure8" at time t (the last end of its thread).
Eigen::Vector3d figure8MovingEnd(double timeS);
// The visible length of "pulled" at time t: 40 mm + a 9.7 mm/s triangle wave of 70 mm.
double pulledLengthMm(double timeS);

}  // namespace strand::eval
