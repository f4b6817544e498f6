// Frame pairs with known optical flow, for the accuracy tests and the
// benchmarks: a real-looking texture (makeSutureScene plus band-limited
// grain) warped by a known motion. Frames are rendered at 4x resolution
// (bicubic resampling) and box-filtered down, so sub-pixel shifts are exact
// to a few thousandths of a pixel. The truth is defined on frame 1's grid:
// frame2(x + w(x)) = frame1(x).
#pragma once

#include <cstdint>
#include <functional>
#include <vector>

#include "strand/image.hpp"

namespace strand::eval {

struct SyntheticFlowPair {
  Image frame1, frame2;  // 1 channel, [0,1]
  Image truth;           // 2 channels (u right, v down)
  // 1 where the truth is observable: the point stays inside frame 2 (2-pixel
  // margin) and, for layered scenes, is neither occluded nor within 2 pixels
  // of a motion boundary.
  std::vector<std::uint8_t> valid;
};

// Maps a frame-1 point (x, y) to its frame-2 position.
using FlowMotion = std::function<void(double x, double y, double* xOut, double* yOut)>;

// One smooth motion over the whole frame. frame2 is resampled through the
// inverse motion, found by fixed-point iteration (the motion's displacement
// must be a contraction: |grad w| < 1). The texture extends `margin` pixels
// beyond the frame, so content moving in is real texture.
SyntheticFlowPair makeWarpedPair(int width, int height, const FlowMotion& motion, std::uint32_t seed = 1,
                                 int margin = 40);

// A textured ellipse (centre cx, cy; radii rx, ry) translated by (dx, dy)
// over a static textured background.
SyntheticFlowPair makeObjectPair(int width, int height, double cx, double cy, double rx, double ry, double dx,
                                 double dy, std::uint32_t seed = 1);

// Mean endpoint error over the valid pixels.
double meanEndpointError(const Image& flow, const SyntheticFlowPair& pair);

}  // namespace strand::eval
