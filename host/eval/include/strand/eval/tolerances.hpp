// How far a GPU backend may differ from the cpu reference, per stage: the
// one list that `strand validate` (strand/eval/backend_validation.hpp) and
// the cross-backend tests read. docs/validation.md has the table, with each
// value's normalisation, the measured differences it sits above and why.
//
// The differences are float rounding: the GPU programs follow the cpu
// kernels operation for operation, but sums run in another order (workgroup
// tiles, reductions) and drivers may use other transcendental functions.
#pragma once

namespace strand::eval::tolerance {

// Frangi vesselness: max |V - V_cpu| / max |V_cpu|.
inline constexpr double kFrangiVesselness = 1e-4;
// Frangi direction, degrees (sign-free angle), on the strong pixels only:
// where V_cpu > kFrangiStrongFraction * max V_cpu. Elsewhere the direction
// of a near-zero response is noise.
inline constexpr double kFrangiDirectionDeg = 0.1;
inline constexpr double kFrangiStrongFraction = 0.01;
// Frangi winning-scale index: the fraction of the strong pixels whose index
// differs. Two scales with nearly equal responses can swap on rounding.
inline constexpr double kFrangiScaleMismatch = 0.005;

// Directional blur: max over pixels of min(|b - b_cpu|, |b + b_cpu|) /
// max |b_cpu| (the blurred field is defined up to the sign of the vector).
inline constexpr double kBlurSign = 1e-5;
inline constexpr double kBlurTensor = 1e-5;

// Optical flow: mean endpoint difference to the cpu flow, pixels.
inline constexpr double kFlowMeanEndpointPx = 0.01;

// Remap: max |r - r_cpu| / max(1, max |r_cpu|).
inline constexpr double kRemap = 1e-4;

// Project / deproject: per output port, max |o - o_cpu| / max(1, max |o_cpu|),
// the worst port.
inline constexpr double kProject = 2e-6;
inline constexpr double kDeproject = 1e-5;

// Reproject: max |xyz - xyz_cpu| / max |xyz_cpu|; the validity flag must match exactly.
inline constexpr double kReproject = 1e-6;

}  // namespace strand::eval::tolerance
