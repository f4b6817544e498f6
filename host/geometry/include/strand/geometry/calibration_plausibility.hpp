// Checks that a calibration's numbers look like a real lens and a real rig.
// A calibration can fit its views to a small RMS and still be wrong where
// the views did not reach (the image corners, other depths): typically
// radial terms of huge, alternating magnitude that cancel over the pattern,
// a principal point far from the centre, or two cameras of one rig whose
// focal lengths disagree. These are warnings, not errors: a fisheye-like
// lens, a cropped sensor or a rig of two different lenses is legitimate.
//
// The radial terms are judged by what they do at the image corner, not by
// their raw values (k_i scales with f^(2i)): with r the corner's distance
// from the principal point in normalised units, c_i = k_i r^(2i) is how far
// term i alone moves the corner, as a fraction of its radius.
//   - any |c_i| > kMaxRadialTerm (1.0): one term moves the corner by more
//     than its own radius;
//   - the largest |c_i| > kCancellingTerm (0.5) while |sum c_i| is below a
//     quarter of it: large terms of opposite sign cancelling each other;
//   - r (1 + k1 r^2 + k2 r^4 + k3 r^6) not increasing somewhere in [0, r]:
//     the model folds the image back on itself inside the frame;
//   - |p1| or |p2| > kMaxTangential (0.02): decentring that large is not a
//     lens (typical values are 1e-3);
//   - the principal point more than kMaxPrincipalOffset (15 %) of the width
//     (height) from the image centre: sensors are centred to a few percent;
//   - fy / fx off 1 by more than kMaxAspect (5 %): pixels are square;
//   - the two cameras' fx (or fy) differing by more than kMaxFocalMismatch
//     (10 %) of their mean: the two cameras of a rig are usually twins.
#pragma once

#include <string>
#include <vector>

#include "strand/geometry/camera.hpp"
#include "strand/geometry/mirror_calibration.hpp"

namespace strand::geometry {

inline constexpr double kMaxRadialTerm = 1.0;
inline constexpr double kCancellingTerm = 0.5;
inline constexpr double kMaxTangential = 0.02;
inline constexpr double kMaxPrincipalOffset = 0.15;
inline constexpr double kMaxAspect = 0.05;
inline constexpr double kMaxFocalMismatch = 0.10;

// One line per finding, each starting with `name` ("left camera: k1 ...");
// empty when the camera looks plausible. Needs width and height set.
std::vector<std::string> implausibleIntrinsics(const Intrinsics& camera, const std::string& name);
// Both cameras, then the focal lengths of the pair.
std::vector<std::string> implausibleRig(const StereoRig& rig);

// A mirror calibration that "converged" to a result no mirror gives. Unlike
// the lens checks these are errors (calibrate-mirror writes nothing):
//   - the distance d not finite and positive, or farther than the mirrored
//     pattern (mirrorPatternDistance, mm): the plane lies between the camera
//     and every virtual point it shows;
//   - a direct or mirror RMS residual over kMaxMirrorResidualPx (5 px): a
//     fit that leaves pixels that far off explains nothing (good fits are
//     well under 1 px).
inline constexpr double kMaxMirrorResidualPx = 5.0;
std::vector<std::string> implausibleMirror(const MirrorCalibration& c, double mirrorPatternDistance);

}  // namespace strand::geometry
