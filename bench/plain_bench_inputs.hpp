// Synthetic benchmark inputs in plain C++ for strand_gpu_bench, which links
// only the engine (no OpenCV, no host/ libraries) so that it runs on a bare
// GPU machine. They stand in for eval::SyntheticBenchInputs: a scene of thin
// bright lines over noise, a smooth texture shifted by a known sub-pixel
// motion, a radial-distortion map and random curve samples before a rig.
#pragma once

#include <cstdint>
#include <map>
#include <string>

#include "strand/stage_registry.hpp"

namespace strand::bench {

class PlainBenchInputs final : public BenchInputs {
 public:
  explicit PlainBenchInputs(std::uint32_t seed = 11) : seed_(seed) {}
  Image scene(int width, int height) override;
  // "previous" and "image": the texture and the same texture moved by
  // (1.3, -0.7) px, evaluated analytically so the shift is exact.
  std::map<std::string, Image> movingPair(int width, int height) override;
  Image rectificationMap(int width, int height) override;
  Image disparity(int width, int height) override;
  std::map<std::string, Image> curveSamples(int width, int height) override;
  ProjectionParams projection() override;
  ReprojectParams reprojection() override;

 private:
  std::uint32_t seed_;
};

}  // namespace strand::bench
