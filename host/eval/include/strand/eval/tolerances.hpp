// How far a GPU backend may differ from the cpu reference, per stage: the
// one list that `strand validate` (strand/eval/backend_validation.hpp) and
// the cross-backend tests read. docs/validation.md has the table, with each
// value's normalisation, the measured differences it sits above and why.
//
// The differences are float rounding: the GPU programs follow the cpu
// kernels operation for operation, but drivers may fuse a multiply and an
// add (LLVM in lavapipe may; not PoCL: kernels/common.clh turns FP_CONTRACT
// off) and use other sqrt/exp/atan2 roundings. "Measured" is the largest
// difference of `strand validate` on lavapipe (LLVM 15.0.6) and PoCL 3.1
// over the synthetic scene at 128x96 and 640x480 and five photographs of
// scikit-image's data folder, each with the default and with other stage
// parameters (docs/validation.md lists the runs). Where both drivers agree
// with the cpu exactly (measured 0), the value is a float32 rounding budget:
// a few units in the last place (ulp, 1.19e-7 relative) of the output scale.
// A tolerance sits 2.5 to 5 times above the largest measurement.
#pragma once

namespace strand::eval::tolerance {

// Frangi vesselness: max |V - V_cpu| / max |V_cpu|. Measured 3.8e-7 (lavapipe),
// 1.2e-7 (PoCL).
inline constexpr double kFrangiVesselness = 1e-6;
// Frangi direction, degrees (sign-free angle), on the strong pixels only:
// where V_cpu > kFrangiStrongFraction * max V_cpu (elsewhere the direction of
// a near-zero response is noise). Measured 5.9e-6 deg (lavapipe), 4.6e-6 (PoCL):
// about one ulp of the angle (1.19e-7 rad = 6.8e-6 deg).
inline constexpr double kFrangiDirectionDeg = 3e-5;
inline constexpr double kFrangiStrongFraction = 0.01;
// Frangi winning-scale index: the fraction of the strong pixels whose index
// differs. Two scales with nearly equal responses can swap on one ulp.
// Measured 0 on both drivers.
inline constexpr double kFrangiScaleMismatch = 1e-3;
// The same over every pixel, V = 0 included, where every scale ties and the
// first must win (tests/frangi_backends_test.cpp, 128x96): how many indices
// may differ. Measured 0 of 12288 on both drivers.
inline constexpr int kFrangiScaleMismatchPixels = 0;
// An image against the middle of its mirrored 3x3 tiling on one backend
// (the reflect border), relative to max V: the same taps over the same
// values in the same order. Measured 0 on cpu, lavapipe and PoCL: exact.
inline constexpr double kFrangiTiling = 0.0;

// Directional blur: per pixel d = min(|b - b_cpu|, |b + b_cpu|) / max |b_cpu|
// (the blurred field is defined up to the sign of the vector).
//
// Sign mode: the largest d once the worst kBlurSignOutlierFraction of the
// pixels are set aside. Its `d > 0` test flips on rounding when a neighbour
// is nearly perpendicular to the running sum, which moves that one pixel by
// up to twice the neighbour's weighted magnitude, not by a rounding (on
// lavapipe: 2 of the 262144 pixels of camera.png above 1e-5, the worst
// 1.0e-3). Measured 2.8e-7 (lavapipe), 7.1e-8 (PoCL).
inline constexpr double kBlurSignOutlierFraction = 1e-4;
inline constexpr double kBlurSign = 1e-6;
// Tensor mode: the largest d, every pixel. Resolving the double angle takes
// x = m sqrt((1 + cos 2p) / 2): near a vertical direction (cos 2p = -1) an
// error of one ulp in cos 2p becomes m sqrt(ulp / 2) = 2.4e-4 m in x, so
// rounding reaches sqrt(ulp), not ulp. Measured 8.2e-5 (lavapipe), 4.4e-5
// (PoCL), both on astronaut.png (a user reported 2.5e-5 on lavapipe against
// the 1e-5 this used to be).
inline constexpr double kBlurTensor = 2e-4;

// Optical flow: mean endpoint difference to the cpu flow, pixels. Measured
// 5.6e-7 px (lavapipe), 0 (PoCL).
inline constexpr double kFlowMeanEndpointPx = 2e-6;
// One pass of the flow (blur, gradient, downsample, upsample) against the cpu
// pass on the same input, every pixel: max |p - p_cpu| / max(1, max |p_cpu|)
// (tests/optical_flow_passes_test.cpp, 37x23, 75x53, 23x41, every level).
// Measured 0 on both drivers: exact (one bilinear sample or one tap sum in
// the cpu's order; no sqrt, exp or atan2).
inline constexpr double kFlowPassRelative = 0.0;

// Remap: max |r - r_cpu| / max(1, max |r_cpu|). Measured 0 on both drivers;
// bilinear interpolation is 8 roundings of values <= 1.
inline constexpr double kRemap = 1e-6;

// Project / deproject: per output port, max |o - o_cpu| / max(1, max |o_cpu|),
// the worst port. Measured 0 on both drivers. Project: about 16 ulp of the
// port's scale (pixels ~600 carry a 6e-5 ulp); deproject: a 3x3 QR whose
// error grows with the condition number (up to ~20 for the bench rig).
inline constexpr double kProject = 2e-6;
inline constexpr double kDeproject = 1e-5;

// Reproject: max |xyz - xyz_cpu| / max |xyz_cpu| (8 ulp); the validity flag
// must match exactly. Measured 0 on both drivers.
inline constexpr double kReproject = 1e-6;

}  // namespace strand::eval::tolerance
