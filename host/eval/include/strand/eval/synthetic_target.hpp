// Ground-truth images of calibration patterns: a planar pattern drawn
// through a View (distortion and mirror views included) by casting a ray per
// sub-sample, for the tests and for trying the calibration commands without
// a camera.
#pragma once

#include <opencv2/core.hpp>

#include "strand/geometry/camera_model.hpp"
#include "strand/geometry/pattern.hpp"

namespace strand::eval {

// Reflectance of the pattern at (x, y) in its plane (mm): 0 black, 1 white,
// or -1 off the target. The target has a white border of one spacing.
double patternReflectance(const geometry::PatternSpec& pattern, double x, double y);

// Draws the pattern (pose: pattern -> world) into an 8-bit one-channel
// image where the view's rays hit it (front or back face), inside `region`
// (empty: the whole image). supersample^2 rays per pixel; pixels the
// target covers partly are blended with what is already there.
void drawTarget(cv::Mat& image, const geometry::View& view, const geometry::PatternSpec& pattern,
                const geometry::Pose& patternToWorld, cv::Rect region = {}, int supersample = 3);

// Pose world -> camera of a camera at `centre` looking at `target`, its y
// axis (image down) as close to `down` as the view direction allows.
geometry::Pose lookAt(const Eigen::Vector3d& centre, const Eigen::Vector3d& target,
                      const Eigen::Vector3d& down = Eigen::Vector3d(0, 1, 0));

// A new image of the given size and background grey level with the target drawn.
cv::Mat renderTarget(cv::Size size, const geometry::View& view, const geometry::PatternSpec& pattern,
                     const geometry::Pose& patternToWorld, int supersample = 3, int background = 100);

}  // namespace strand::eval
