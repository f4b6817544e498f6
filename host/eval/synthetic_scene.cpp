#include "strand/eval/synthetic_scene.hpp"

#include <cmath>
#include <opencv2/imgproc.hpp>
#include <random>
#include <vector>

namespace strand::eval {

cv::Mat makeSutureScene(int width, int height, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> uni(0.0f, 1.0f);
  const float scale = static_cast<float>(std::min(width, height)) / 96.0f;
  // Tissue: low-frequency texture plus fine grain.
  cv::Mat coarse(std::max(2, height / 24), std::max(2, width / 24), CV_32F);
  for (int y = 0; y < coarse.rows; ++y)
    for (int x = 0; x < coarse.cols; ++x) coarse.at<float>(y, x) = 0.45f + 0.2f * uni(rng);
  cv::Mat tissue;
  cv::resize(coarse, tissue, cv::Size(width, height), 0, 0, cv::INTER_CUBIC);
  cv::Mat grain(height, width, CV_32F);
  cv::randn(grain, 0.0, 0.015);
  tissue += grain;

  // Threads: smooth random curves drawn anti-aliased, then given a Gaussian
  // profile.
  cv::Mat threads(height, width, CV_32F, cv::Scalar(0));
  const int shift = 4;
  const float fix = static_cast<float>(1 << shift);
  auto curve = [&](float x0, float y0, float x1, float y1, float bend, float loop) {
    std::vector<cv::Point> pts;
    for (int i = 0; i <= 400; ++i) {
      const float t = static_cast<float>(i) / 400.0f;
      float x = x0 + (x1 - x0) * t, y = y0 + (y1 - y0) * t;
      const float nx = -(y1 - y0), ny = x1 - x0;
      const float len = std::hypot(nx, ny);
      const float b = bend * std::sin(3.14159f * t) + loop * std::sin(2 * 3.14159f * t);
      x += b * nx / len;
      y += b * ny / len;
      if (loop != 0) {  // a small loop that crosses itself
        const float a = 6.28318f * std::max(0.0f, std::min(1.0f, (t - 0.45f) / 0.1f));
        x += 6.0f * scale * (std::cos(a) - 1.0f) * (t > 0.45f && t < 0.55f ? 1.0f : 0.0f);
        y += 6.0f * scale * std::sin(a) * (t > 0.45f && t < 0.55f ? 1.0f : 0.0f);
      }
      pts.emplace_back(static_cast<int>(x * fix), static_cast<int>(y * fix));
    }
    cv::polylines(threads, pts, false, cv::Scalar(1.0), 1, cv::LINE_AA, shift);
  };
  const float w = static_cast<float>(width), h = static_cast<float>(height);
  curve(0.05f * w, 0.2f * h, 0.95f * w, 0.7f * h, 0.15f * h, 0.0f);
  curve(0.1f * w, 0.85f * h, 0.85f * w, 0.1f * h, -0.1f * h, 0.05f * h);
  curve(0.3f * w, 0.05f * h, 0.45f * w, 0.95f * h, 0.08f * w, 0.0f);
  cv::GaussianBlur(threads, threads, cv::Size(), 1.2 * scale);
  double mx = 0;
  cv::minMaxLoc(threads, nullptr, &mx);
  if (mx > 0) threads *= 1.0 / mx;

  cv::Mat frame = tissue - 0.3f * threads;
  // A bright instrument shaft entering from the right.
  cv::Mat tool(height, width, CV_32F, cv::Scalar(0));
  cv::line(tool, cv::Point(width, static_cast<int>(0.35f * h)),
           cv::Point(static_cast<int>(0.7f * w), static_cast<int>(0.5f * h)), cv::Scalar(1.0),
           std::max(1, static_cast<int>(4 * scale)), cv::LINE_AA);
  cv::GaussianBlur(tool, tool, cv::Size(), 1.0 * scale);
  frame += 0.3f * tool;
  cv::Mat out;
  frame.convertTo(out, CV_8U, 255.0);
  return out;
}

std::vector<cv::Mat> makeSutureVideo(int width, int height, int frames, int panPixels, std::uint32_t seed) {
  const int travel = std::max(0, frames - 1) * std::max(0, panPixels);
  const cv::Mat wide = makeSutureScene(width + travel, height, seed);
  std::vector<cv::Mat> clip;
  for (int i = 0; i < frames; ++i)
    clip.push_back(wide(cv::Rect(i * std::max(0, panPixels), 0, width, height)).clone());
  return clip;
}

}  // namespace strand::eval
