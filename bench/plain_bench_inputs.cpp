#include "plain_bench_inputs.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <random>

namespace strand::bench {

namespace {

constexpr double kPi = 3.14159265358979323846;

// Distance from (x, y) to the segment a-b.
double segmentDistance(double x, double y, double ax, double ay, double bx, double by) {
  const double dx = bx - ax, dy = by - ay;
  const double len2 = dx * dx + dy * dy;
  const double t = len2 > 0 ? std::clamp(((x - ax) * dx + (y - ay) * dy) / len2, 0.0, 1.0) : 0.0;
  const double px = ax + t * dx - x, py = ay + t * dy - y;
  return std::sqrt(px * px + py * py);
}

// A smooth texture: a few plane waves of 20..90 px wavelength, so every
// pyramid level of the flow sees structure and the shift is exact.
struct Texture {
  struct Wave {
    double kx, ky, phase, amplitude;
  };
  std::vector<Wave> waves;
  explicit Texture(std::uint32_t seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> angle(0.0, 2.0 * kPi), wavelength(20.0, 90.0), amp(0.04, 0.09);
    for (int i = 0; i < 10; ++i) {
      const double a = angle(rng), k = 2.0 * kPi / wavelength(rng);
      waves.push_back({k * std::cos(a), k * std::sin(a), angle(rng), amp(rng)});
    }
  }
  float at(double x, double y) const {
    double v = 0.5;
    for (const Wave& w : waves) v += w.amplitude * std::sin(w.kx * x + w.ky * y + w.phase);
    return static_cast<float>(std::clamp(v, 0.0, 1.0));
  }
};

using Vec3 = std::array<double, 3>;

double dot(const Vec3& a, const Vec3& b) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

Vec3 normalized(const Vec3& a) {
  const double n = std::sqrt(dot(a, a));
  return {a[0] / n, a[1] / n, a[2] / n};
}

Vec3 cross(const Vec3& a, const Vec3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}

}  // namespace

Image PlainBenchInputs::scene(int width, int height) {
  std::mt19937 rng(seed_);
  std::uniform_real_distribution<double> ux(0.0, width - 1.0), uy(0.0, height - 1.0), amp(0.5, 0.8),
      halfWidth(0.8, 2.0);
  std::normal_distribution<float> noise(0.0f, 0.03f);
  Image img(width, height, 1, 0.15f);
  // Thin bright lines of Gaussian profile, drawn only inside their bounding box.
  const int lines = 16;
  for (int i = 0; i < lines; ++i) {
    const double ax = ux(rng), ay = uy(rng), bx = ux(rng), by = uy(rng), a = amp(rng), s = halfWidth(rng);
    const int pad = static_cast<int>(std::ceil(4.0 * s));
    const int x0 = std::max(0, static_cast<int>(std::min(ax, bx)) - pad);
    const int x1 = std::min(width - 1, static_cast<int>(std::max(ax, bx)) + pad);
    const int y0 = std::max(0, static_cast<int>(std::min(ay, by)) - pad);
    const int y1 = std::min(height - 1, static_cast<int>(std::max(ay, by)) + pad);
    for (int y = y0; y <= y1; ++y) {
      for (int x = x0; x <= x1; ++x) {
        const double d = segmentDistance(x, y, ax, ay, bx, by);
        if (d > pad) continue;
        float& p = img.at(x, y);
        p = std::max(p, static_cast<float>(0.15 + a * std::exp(-d * d / (2.0 * s * s))));
      }
    }
  }
  for (std::size_t i = 0; i < img.pixelCount(); ++i) {
    img.data()[i] = std::clamp(img.data()[i] + noise(rng), 0.0f, 1.0f);
  }
  return img;
}

std::map<std::string, Image> PlainBenchInputs::movingPair(int width, int height) {
  const Texture texture(seed_);
  Image previous(width, height, 1), image(width, height, 1);
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      previous.at(x, y) = texture.at(x, y);
      // Content moves by (+1.3, -0.7): the new frame at p shows the old one at p - motion.
      image.at(x, y) = texture.at(x - 1.3, y + 0.7);
    }
  }
  return {{"previous", previous}, {"image", image}};
}

Image PlainBenchInputs::rectificationMap(int width, int height) {
  // A barrel-distortion correction about a slightly offset centre, as a
  // rectification map is: smooth, mostly inside the source.
  Image map(width, height, 2);
  const double cx = 0.5 * (width - 1) + 1.5, cy = 0.5 * (height - 1) - 2.0, f = 1.25 * width;
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      const double nx = (x - cx) / f, ny = (y - cy) / f, r2 = nx * nx + ny * ny;
      const double k = 1.0 - 0.21 * r2 + 0.08 * r2 * r2;
      map.at(x, y, 0) = static_cast<float>(cx + f * nx * k);
      map.at(x, y, 1) = static_cast<float>(cy + f * ny * k);
    }
  }
  return map;
}

Image PlainBenchInputs::disparity(int width, int height) {
  Image d(width, height, 1);
  std::mt19937 rng(seed_ + 1);
  std::uniform_real_distribution<float> u(4.0f, 80.0f);
  for (std::size_t i = 0; i < d.pixelCount(); ++i) d.data()[i] = u(rng);
  return d;
}

std::map<std::string, Image> PlainBenchInputs::curveSamples(int width, int height) {
  // One random point in front of the rig per pixel, with a random
  // orthonormal frame (Gram-Schmidt of two random vectors).
  std::mt19937 rng(seed_ + 2);
  std::uniform_real_distribution<double> u(-1.0, 1.0), z(250.0, 450.0);
  Image pts(width, height, 3), tan(width, height, 3), nor(width, height, 3), bin(width, height, 3);
  for (std::size_t i = 0; i < pts.pixelCount(); ++i) {
    const double depth = z(rng);
    const Vec3 p{u(rng) * 0.25 * depth, u(rng) * 0.2 * depth, depth};
    Vec3 t{u(rng), u(rng), u(rng)}, b{u(rng), u(rng), u(rng)};
    if (dot(t, t) < 1e-6) t = {1, 0, 0};
    t = normalized(t);
    const double along = dot(b, t);
    Vec3 n{b[0] - along * t[0], b[1] - along * t[1], b[2] - along * t[2]};
    if (dot(n, n) < 1e-6) n = std::abs(t[0]) < 0.9 ? cross(t, {1, 0, 0}) : cross(t, {0, 1, 0});
    n = normalized(n);
    const Vec3 bn = cross(t, n);
    for (int k = 0; k < 3; ++k) {
      pts.data()[3 * i + k] = static_cast<float>(p[k]);
      tan.data()[3 * i + k] = static_cast<float>(t[k]);
      nor.data()[3 * i + k] = static_cast<float>(n[k]);
      bin.data()[3 * i + k] = static_cast<float>(bn[k]);
    }
  }
  return {{"points", pts}, {"tangents", tan}, {"normals", nor}, {"binormals", bin}};
}

ProjectionParams PlainBenchInputs::projection() {
  // A 640x480 stereo rig with a 60 mm baseline, the right camera turned
  // inwards by 0.06 rad, both with mild barrel distortion.
  ProjectionParams p;
  p.left.fx = p.left.fy = 800.0;
  p.left.cx = 319.5;
  p.left.cy = 239.5;
  p.left.distortion = {-0.21, 0.08, 0.0012, -0.0007, -0.01};
  p.right = p.left;
  p.right.fx = p.right.fy = 808.0;
  p.right.distortion = {-0.18, 0.05, -0.0009, 0.0011, 0.004};
  const double c = std::cos(-0.06), s = std::sin(-0.06);
  p.right.rotation = {c, 0, s, 0, 1, 0, -s, 0, c};
  p.right.translation = {-60.0, 0.4, 1.2};
  return p;
}

ReprojectParams PlainBenchInputs::reprojection() {
  // Q of the rectified rig above (cv::stereoRectify's layout, Tx = -60).
  ReprojectParams r;
  r.q = {1, 0, 0, -319.5, 0, 1, 0, -239.5, 0, 0, 0, 800.0, 0, 0, 1.0 / 60.0, 0};
  return r;
}

}  // namespace strand::bench
