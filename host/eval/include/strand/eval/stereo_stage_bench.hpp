// `strand bench` for the stereo device stages: remap (a rectification map
// over a synthetic frame), project and deproject (W x H curve samples in
// front of a synthetic rig; mpix_per_s then counts millions of samples per
// second) and reproject (a random disparity map). Same timing rules and
// result fields as benchStage.
#pragma once

#include <string>
#include <vector>

#include "strand/backend.hpp"
#include "strand/eval/stage_bench.hpp"
#include "strand/geometry/camera.hpp"
#include "strand/geometry/projection.hpp"
#include "strand/image.hpp"

namespace strand::eval {

bool isStereoBenchStage(const std::string& stage);  // remap | project | deproject | reproject
StageBenchResult benchStereoStage(Backend& backend, const StageBenchConfig& config);

// The benchmark's inputs, shared with bench/stereo_bench.cpp so the OpenCV
// baselines time the same data.
geometry::StereoRig benchRig(int width, int height);  // rectified, 60 mm baseline
Image benchRemapMap(int width, int height);           // the rig's left rectification map
std::vector<geometry::CurveFrame> benchFrames(int count, std::uint32_t seed = 5);
Image benchDisparity(int width, int height);

}  // namespace strand::eval
