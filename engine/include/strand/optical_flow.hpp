// Dense variational optical flow of Brox, Bruhn, Papenberg and Weickert
// (ECCV 2004), as used by Chen (CMU thesis, section 4.1.3) for tissue-motion
// segmentation. This is the stage's one host-side description: parameters,
// defaults, validation and the pyramid layout, shared by the cpu, vulkan and
// opencl implementations (engine/cpu/optical_flow.cpp,
// engine/gpu/optical_flow.cpp, shaders/optical_flow.comp,
// kernels/optical_flow.cl). docs/optical-flow.md has the discretisation.
//
// Energy, with w = (u, v) and Psi(s^2) = sqrt(s^2 + epsilon^2):
//   E(w) = sum Psi(|I2(x+w) - I1(x)|^2 + gamma |grad I2(x+w) - grad I1(x)|^2)
//        + alpha sum Psi(|grad u|^2 + |grad v|^2)
#pragma once

#include <memory>
#include <vector>

#include "strand/backend.hpp"
#include "strand/image.hpp"
#include "strand/stage.hpp"

namespace strand {

// How an image is read outside its borders: the derivative stencils (so
// also the derivatives that the warp interpolates), the Gaussian taps and
// the flow differences of the smoothness term. A pixel whose warped
// position leaves frame 2 has no data to match: its data term is dropped and
// the smoothness term fills its flow in (a clamped or mirrored frame would
// invent matches there and let the flow drift).
enum class FlowBorder {
  Clamp,   // nearest edge pixel (replicate)
  Mirror,  // reflected about the edge pixel centre: -1 -> 1, w -> w-2
};

// The frames are grey values in [0,1]; alpha is in those units (Brox's
// alpha for [0,255] images divided by 255). The defaults were chosen on
// Yosemite and the three Sintel pairs (docs/optical-flow.md has every
// measurement and the commands); the synthetic warps of
// tests/optical_flow_accuracy_test.cpp check them.
struct FlowParams {
  // Smoothness weight. Larger: smoother flow, less noise, rounder motion
  // boundaries. 0.08 is the largest that keeps Sintel clean_medium (46 px
  // motion) under 1.5 px EPE; Yosemite prefers 0.15 (AAE 1.84 vs 2.24
  // degrees without sky) but then clean_medium fails (3.8 px).
  float alpha = 0.08f;
  // Weight of gradient constancy against grey-value constancy inside the one
  // robust data term. 20 is best on Sintel (shading changes, the sky and
  // motion blur favour the gradient term); 5-10 is slightly better on
  // Yosemite without sky.
  float gamma = 20.0f;
  // The robust function's epsilon (Brox's 0.001); it keeps Psi' bounded
  // where a residual vanishes.
  float epsilon = 0.001f;
  // Pyramid scale factor per level, 0 < eta < 1. 0.9 is a little more
  // accurate (Sintel clean_easy 0.225 vs 0.229 px) for 1.7x the time.
  float eta = 0.75f;
  // Gaussian pre-smoothing of both frames at full resolution, in pixels
  // (0 turns it off). Removes aliasing and noise before the derivatives:
  // 0.5 is 0.007 px better on Sintel clean_easy but 0.5 degrees worse on
  // Yosemite without sky; 1.2 is 0.12 degrees better there but 0.016 px
  // worse on clean_easy.
  float presmooth = 0.8f;
  // The coarsest level keeps min(width, height) >= minLevelSize. The
  // linearisation reaches about 1-2 px per level, so the coarsest level must
  // shrink the largest motion to that: with 8, a 120-pixel-high frame takes
  // ~20 px and a 436-pixel-high one ~80 px. Smaller levels cost nothing
  // measurable (their area is tiny).
  int minLevelSize = 8;
  // Number of pyramid levels; 0 picks the most that minLevelSize allows.
  int levels = 0;
  // Fixed-point (warping) iterations per level: 3 costs 0.008 px on Sintel
  // clean_easy, 10 gains 0.009 px for 1.5x the time.
  int outerIterations = 5;
  // Lagged-nonlinearity iterations per warp: the robust weights are
  // recomputed from the current increment this many times (1 costs
  // 0.009 px on Sintel clean_easy).
  int innerIterations = 2;
  // Red-black SOR sweeps per inner iteration (one sweep = red then black).
  // The increment starts at 0 every warp and needs few: 15 or 30 change
  // no Sintel or Yosemite error by more than 0.01.
  int sorIterations = 10;
  // SOR relaxation, 0 < omega < 2: with 10 sweeps 1.9 converges furthest
  // (1.8: +0.004 px, 1.6: +0.018 px on Sintel clean_easy).
  float omega = 1.9f;
  FlowBorder border = FlowBorder::Clamp;

  // Throws InvalidArgument naming the offending parameter. With width and
  // height > 0 it also checks that the pyramid can be built for that size.
  void validate(int width = 0, int height = 0) const;
};

// One pyramid level's size; level 0 is the input resolution.
struct FlowLevel {
  int width = 0;
  int height = 0;
};
// The level sizes for a frame (level 0 first): level k is round(eta^k * size)
// per axis. Throws InvalidArgument when the pyramid cannot be built (the frame
// is smaller than minLevelSize, or `levels` asks for more than fit).
std::vector<FlowLevel> flowPyramid(const FlowParams& params, int width, int height);

// Normalised Gaussian taps of half-width ceil(3 sigma) (2r+1 values); the
// one table the cpu and GPU paths both use. sigma <= 0 gives the identity {1}.
std::vector<float> flowGaussianTaps(float sigma);
// The anti-aliasing blur before each downsampling step by eta.
float flowAntiAliasSigma(float eta);

// Dense Brox 2004 flow from frame1 to frame2 (u right, v down): a 2-channel
// Image. Frames: 1 channel, grey values in [0,1], the same size. Runs the same
// code as makeOpticalFlowStage through a one-slot Pipeline.
Image estimateFlow(Backend& backend, const Image& frame1, const Image& frame2, const FlowParams& params);

// in: "previous" (1 ch, frame t-1) and "image" (1 ch, frame t); out: "flow"
// (2 ch, from "previous" to "image"). Run it with PipelineOptions.inputs =
// {{"previous", 1}, {"image", 1}}.
std::unique_ptr<Stage> makeOpticalFlowStage(const FlowParams& params);

}  // namespace strand
