#include "strand/eval/flow_eval_synthetic.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "strand/error.hpp"
#include "strand/eval/flow_eval.hpp"
#include "strand/eval/synthetic_scene.hpp"
#include "strand/io/convert.hpp"

namespace strand::eval {
namespace {

// Frames are rendered at kSuper times the resolution and box-filtered down:
// an interpolated sub-pixel shift then has a phase error kSuper times
// smaller than bicubic resampling at frame resolution would give, so the
// truth is accurate to ~0.005 px rather than ~0.05 px.
constexpr int kSuper = 4;

// The texture canvas (at kSuper resolution): the suture scene (tissue,
// threads, an instrument) plus grain with a ~2-pixel correlation length
// (speckle-like detail for the data term).
cv::Mat textureCanvas(int w, int h, std::uint32_t seed) {
  cv::Mat scene;
  makeSutureScene(w * kSuper, h * kSuper, seed).convertTo(scene, CV_32F, 1.0 / 255.0);
  cv::GaussianBlur(scene, scene, cv::Size(), 0.8 * kSuper);
  cv::Mat grain(h, w, CV_32F);
  cv::RNG rng(seed * 7919u + 13u);
  rng.fill(grain, cv::RNG::NORMAL, 0.0, 1.0);
  cv::resize(grain, grain, scene.size(), 0, 0, cv::INTER_CUBIC);
  cv::GaussianBlur(grain, grain, cv::Size(), 1.5 * kSuper);
  cv::Mat out = scene + 0.25f * grain;
  cv::min(cv::max(out, 0.0), 1.0, out);
  return out;
}

// Frame pixel (x, y) of a frame with `margin` -> canvas coordinates: the
// centre of its kSuper x kSuper block.
float toCanvas(double x, int margin) {
  return static_cast<float>((x + margin) * kSuper + 0.5 * (kSuper - 1));
}

// Samples the canvas at the canvas coordinates of every super-sampled point
// of the frame, then averages each kSuper x kSuper block.
Image render(const cv::Mat& canvas, const cv::Mat& mapX, const cv::Mat& mapY) {
  cv::Mat fine, out;
  cv::remap(canvas, fine, mapX, mapY, cv::INTER_CUBIC, cv::BORDER_REFLECT);
  cv::resize(fine, out, cv::Size(mapX.cols / kSuper, mapX.rows / kSuper), 0, 0, cv::INTER_AREA);
  cv::min(cv::max(out, 0.0), 1.0, out);
  return io::fromMat(out);
}

// The frame position of super-sample (X, Y).
double subPixel(int X) {
  return (X - 0.5 * (kSuper - 1)) / kSuper;
}

bool inside(double x, double y, int w, int h) {
  return x >= 2 && y >= 2 && x <= w - 3 && y <= h - 3;
}

}  // namespace

SyntheticFlowPair makeWarpedPair(int width, int height, const FlowMotion& motion, std::uint32_t seed,
                                 int margin) {
  require(width > 0 && height > 0 && margin >= 0, ErrorCode::InvalidArgument, "synthetic flow", "bad size");
  const cv::Mat canvas = textureCanvas(width + 2 * margin, height + 2 * margin, seed);
  const int W = width * kSuper, H = height * kSuper;
  cv::Mat idX(H, W, CV_32F), idY(H, W, CV_32F), invX(H, W, CV_32F), invY(H, W, CV_32F);
  for (int Y = 0; Y < H; ++Y) {
    for (int X = 0; X < W; ++X) {
      const double x = subPixel(X), y = subPixel(Y);
      idX.at<float>(Y, X) = toCanvas(x, margin);
      idY.at<float>(Y, X) = toCanvas(y, margin);
      // Inverse motion at this frame-2 point: q = (x, y) - w(q).
      double qx = x, qy = y;
      for (int it = 0; it < 100; ++it) {
        double mx, my;
        motion(qx, qy, &mx, &my);
        const double nx = x - (mx - qx), ny = y - (my - qy);
        const double step = std::hypot(nx - qx, ny - qy);
        qx = nx;
        qy = ny;
        if (step < 1e-9) break;
      }
      invX.at<float>(Y, X) = toCanvas(qx, margin);
      invY.at<float>(Y, X) = toCanvas(qy, margin);
    }
  }
  SyntheticFlowPair p;
  p.frame1 = render(canvas, idX, idY);
  p.frame2 = render(canvas, invX, invY);
  p.truth = Image(width, height, 2);
  p.valid.assign(static_cast<std::size_t>(width) * height, 0);
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      double fx, fy;
      motion(x, y, &fx, &fy);
      p.truth.at(x, y, 0) = static_cast<float>(fx - x);
      p.truth.at(x, y, 1) = static_cast<float>(fy - y);
      p.valid[static_cast<std::size_t>(y) * width + x] = inside(fx, fy, width, height);
    }
  }
  return p;
}

SyntheticFlowPair makeObjectPair(int width, int height, double cx, double cy, double rx, double ry, double dx,
                                 double dy, std::uint32_t seed) {
  require(width > 0 && height > 0 && rx > 0 && ry > 0, ErrorCode::InvalidArgument, "synthetic flow",
          "bad size");
  const int margin = static_cast<int>(std::ceil(std::max(std::fabs(dx), std::fabs(dy)))) + 8;
  const cv::Mat bg = textureCanvas(width + 2 * margin, height + 2 * margin, seed);
  const cv::Mat obj = textureCanvas(width + 2 * margin, height + 2 * margin, seed + 101);
  // < 1 inside the ellipse.
  const auto level = [&](double x, double y) { return std::hypot((x - cx) / rx, (y - cy) / ry); };
  const int W = width * kSuper, H = height * kSuper;
  cv::Mat idX(H, W, CV_32F), idY(H, W, CV_32F), shX(H, W, CV_32F), shY(H, W, CV_32F);
  cv::Mat in1(H, W, CV_32F), in2(H, W, CV_32F);
  for (int Y = 0; Y < H; ++Y) {
    for (int X = 0; X < W; ++X) {
      const double x = subPixel(X), y = subPixel(Y);
      idX.at<float>(Y, X) = toCanvas(x, margin);
      idY.at<float>(Y, X) = toCanvas(y, margin);
      shX.at<float>(Y, X) = toCanvas(x - dx, margin);
      shY.at<float>(Y, X) = toCanvas(y - dy, margin);
      in1.at<float>(Y, X) = level(x, y) < 1.0 ? 1.0f : 0.0f;
      in2.at<float>(Y, X) = level(x - dx, y - dy) < 1.0 ? 1.0f : 0.0f;
    }
  }
  cv::Mat bgFine, obj1, obj2;
  cv::remap(bg, bgFine, idX, idY, cv::INTER_CUBIC, cv::BORDER_REFLECT);
  cv::remap(obj, obj1, idX, idY, cv::INTER_CUBIC, cv::BORDER_REFLECT);
  cv::remap(obj, obj2, shX, shY, cv::INTER_CUBIC, cv::BORDER_REFLECT);
  // Composite at the fine resolution, so the box filter anti-aliases the edge.
  cv::Mat f1 = in1.mul(obj1) + (1.0 - in1).mul(bgFine);
  cv::Mat f2 = in2.mul(obj2) + (1.0 - in2).mul(bgFine);
  cv::resize(f1, f1, cv::Size(width, height), 0, 0, cv::INTER_AREA);
  cv::resize(f2, f2, cv::Size(width, height), 0, 0, cv::INTER_AREA);
  cv::min(cv::max(f1, 0.0), 1.0, f1);
  cv::min(cv::max(f2, 0.0), 1.0, f2);
  SyntheticFlowPair p;
  p.frame1 = io::fromMat(f1);
  p.frame2 = io::fromMat(f2);
  p.truth = Image(width, height, 2);
  p.valid.assign(static_cast<std::size_t>(width) * height, 0);
  const double px = 1.0 / std::min(rx, ry);  // one pixel in ellipse units
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      const double l1 = level(x, y), l2 = level(x - dx, y - dy);
      const bool moving = l1 < 1.0;
      p.truth.at(x, y, 0) = moving ? static_cast<float>(dx) : 0.0f;
      p.truth.at(x, y, 1) = moving ? static_cast<float>(dy) : 0.0f;
      // Away from both edges (frame-1 and frame-2 positions), which also
      // leaves out the occluded and disoccluded background.
      const bool nearEdge = std::fabs(l1 - 1.0) < 2 * px || std::fabs(l2 - 1.0) < 2 * px;
      const bool occluded = !moving && l2 < 1.0;
      const double tx = x + p.truth.at(x, y, 0), ty = y + p.truth.at(x, y, 1);
      p.valid[static_cast<std::size_t>(y) * width + x] =
          !nearEdge && !occluded && inside(tx, ty, width, height);
    }
  }
  return p;
}

double meanEndpointError(const Image& flow, const SyntheticFlowPair& pair) {
  return flowErrors(flow, pair.truth, pair.valid).epe;
}

}  // namespace strand::eval
