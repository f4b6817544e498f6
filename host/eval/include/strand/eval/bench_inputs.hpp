// The synthetic data every benchmark times: the engine's stage registry asks
// for it through strand::BenchInputs, and bench/'s OpenCV baselines call the
// same functions, so both time the same inputs. Remap uses a rectification
// map over the suture scene, project/deproject W x H curve samples in front
// of a rig (mpix_per_s then counts millions of samples per second),
// reproject a random disparity map.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "strand/geometry/camera.hpp"
#include "strand/geometry/projection.hpp"
#include "strand/image.hpp"
#include "strand/stage_registry.hpp"

namespace strand::eval {

constexpr std::uint32_t kBenchSceneSeed = 11;  // the suture scene every benchmark uses

geometry::StereoRig benchRig(int width, int height);  // rectified, 60 mm baseline
Image benchRemapMap(int width, int height);           // the rig's left rectification map
std::vector<geometry::CurveFrame> benchFrames(int count, std::uint32_t seed = 5);
Image benchDisparity(int width, int height);
// Curve frames as the four 3-channel sample images of the project and
// deproject stages ("points", "tangents", "normals", "binormals"), one frame
// per pixel of a width x height image.
std::map<std::string, Image> curveFrameImages(const std::vector<geometry::CurveFrame>& frames, int width,
                                              int height);

// strand::BenchInputs from the functions above and the synthetic scenes.
class SyntheticBenchInputs final : public BenchInputs {
 public:
  Image scene(int width, int height) override;
  std::map<std::string, Image> movingPair(int width, int height) override;
  Image rectificationMap(int width, int height) override { return benchRemapMap(width, height); }
  Image disparity(int width, int height) override { return benchDisparity(width, height); }
  std::map<std::string, Image> curveSamples(int width, int height) override;
  ProjectionParams projection() override;   // the 640x480 bench rig
  ReprojectParams reprojection() override;  // its Q
};

}  // namespace strand::eval
