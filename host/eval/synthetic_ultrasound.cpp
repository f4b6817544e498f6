#include "strand/eval/synthetic_ultrasound.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <opencv2/imgproc.hpp>
#include <random>
#include <string>

#include "strand/error.hpp"
#include "strand/eval/scene_options.hpp"

namespace strand::eval {
namespace {

namespace nd = tracking::needle;
constexpr double kPi = std::numbers::pi;
constexpr double kDegree = kPi / 180.0;

// The insertion: moves for kMoveSeconds, pauses for kPauseSeconds, repeated.
constexpr double kMoveSeconds = 1.6, kPauseSeconds = 0.6;
constexpr double kAngleSwayDeg = 2.0, kAngleSwayPeriod = 7.0;  // the feedback angle's slow sway
constexpr double kDragFraction = 0.3, kDragMemory = 0.5;       // tissue follows 30 % of the last 0.5 s

// One sample of the inserted shaft: its point (bent) and whether it shows.
struct ShaftSample {
  Eigen::Vector2d point;
  double visibility;  // 1 shown, ~0.1 in the dropout
};

double smoothStep(double x) {
  return std::clamp(x, 0.0, 1.0);
}

}  // namespace

void NeedleSceneOptions::validate() const {
  requireSceneSize(width, height, 64, 4096);
  requireSceneFps(fps);
  require(std::isfinite(kinematicsRate) && kinematicsRate > 0 && kinematicsRate <= 10000,
          ErrorCode::InvalidArgument, "kinematicsRate", "must be in (0, 10000] Hz");
  require(std::isfinite(kinematicsDelay) && kinematicsDelay > 0 && std::isfinite(kinematicsJitter) &&
              kinematicsJitter >= 0,
          ErrorCode::InvalidArgument, "kinematicsDelay", "the delay must be > 0 and the jitter >= 0 s");
  require(std::isfinite(lengthNoiseMm) && lengthNoiseMm >= 0 && std::isfinite(angleNoiseDeg) &&
              angleNoiseDeg >= 0,
          ErrorCode::InvalidArgument, "lengthNoiseMm", "feedback noise must be finite and >= 0");
  require(std::isfinite(nominalXOffError) && std::isfinite(nominalYOffError) &&
              std::isfinite(nominalThetaOffError),
          ErrorCode::InvalidArgument, "nominalXOffError", "the nominal calibration's error must be finite");
  require(std::isfinite(curvature) && curvature >= 0 && curvature < 0.01, ErrorCode::InvalidArgument,
          "curvature", "must be in [0, 0.01) 1/px");
  require(std::isfinite(noiseSigma) && noiseSigma >= 0 && noiseSigma <= 100, ErrorCode::InvalidArgument,
          "noiseSigma", "must be 0..100 grey levels");
}

io::Json NeedleFrameTruth::toJson() const {
  io::Json j;
  j["frame"] = frame;
  j["t"] = t;
  j["tip"] = {tip.x(), tip.y()};
  j["entry"] = {entry.x(), entry.y()};
  j["angle_deg"] = angleDeg;
  j["length_px"] = lengthPx;
  j["visible_fraction"] = visibleFraction;
  j["tip_visible"] = tipVisible;
  j["paused"] = paused;
  j["length_mm"] = feedback.length_mm;
  j["angle_feedback_deg"] = feedback.angle_deg;
  j["probe_offset"] = {probeOffset.x(), probeOffset.y()};
  return j;
}

NeedleScene::NeedleScene(const NeedleSceneOptions& options) : options_(options) {
  options_.validate();
  const double w = options_.width, h = options_.height;
  scale_ = std::min(w, h) / 480.0;
  // The design values of a mechanism that pivots above and left of the image.
  true_.p_l = 4.0 * scale_;
  true_.l_off = 60.0 * scale_;
  true_.p_theta = 1.02;
  true_.theta_off = 5.0;
  true_.x_scale = 1.0;
  true_.y_scale = 0.95;
  true_.x_off = 40.0 * w / 480.0;
  true_.y_off = 30.0 * h / 480.0;
  nominal_ = true_;
  nominal_.x_off += options_.nominalXOffError * scale_;
  nominal_.y_off += options_.nominalYOffError * scale_;
  nominal_.theta_off += options_.nominalThetaOffError;
  entryRow_ = 0.12 * h;

  // Travel: from just inside the skin to where the tip nears the right or
  // bottom edge, over the whole angle sway.
  const double phiMin = (true_.p_theta * (angleFeedback0_ - kAngleSwayDeg) + true_.theta_off) * kDegree;
  const double phiMax = (true_.p_theta * (angleFeedback0_ + kAngleSwayDeg) + true_.theta_off) * kDegree;
  const double entryRadius = (entryRow_ + true_.y_off) / (true_.y_scale * std::sin(phiMin));
  startRadius_ = entryRadius + 0.08 * std::min(w, h);
  maxRadius_ = std::min((0.88 * w + true_.x_off) / (true_.x_scale * std::cos(phiMin)),
                        (0.88 * h + true_.y_off) / (true_.y_scale * std::sin(phiMax)));
  speedPx_ = 0.1 * std::min(w, h);

  std::seed_seq seedSeq{options_.seed, 1u};
  std::mt19937 rng(seedSeq);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  dropoutStart_ = (0.25 + 0.15 * unit(rng)) * std::min(w, h);
  dropoutLength_ = 0.1 * std::min(w, h);

  // The tissue, in its own coordinates (image + margin at t = 0): gel above
  // the skin line, then 4-6 layers of random echogenicity with wavy,
  // specular interfaces, times Rayleigh speckle.
  margin_ = static_cast<int>(std::lround(0.15 * std::max(w, h)));
  const int tw = options_.width + 2 * margin_, th = options_.height + 2 * margin_;
  const int layers = 4 + static_cast<int>(unit(rng) * 3.0);
  std::vector<double> boundary, amplitude, wavelength, phase, echo;
  const double skinEnd = entryRow_ + std::max(2.0, 4.0 * scale_);
  const double depth = h + margin_ - skinEnd;
  for (int i = 0; i < layers; ++i) {
    boundary.push_back(skinEnd + depth * (i + 0.3 * unit(rng)) / layers);
    amplitude.push_back(0.02 * h * unit(rng));
    wavelength.push_back((0.6 + 0.9 * unit(rng)) * w);
    phase.push_back(2 * kPi * unit(rng));
    echo.push_back(45.0 + 85.0 * unit(rng));
  }
  const double interfaceHalfWidth = std::max(0.75, 1.5 * scale_);
  cv::Mat echogenicity(th, tw, CV_32F);
  for (int r = 0; r < th; ++r) {
    auto* row = echogenicity.ptr<float>(r);
    const double y = r - margin_;
    for (int c = 0; c < tw; ++c) {
      const double x = c - margin_;
      double value = 8.0;                                // gel
      if (y >= entryRow_ && y < skinEnd) value = 150.0;  // skin line
      if (y >= skinEnd) {
        value = echo.front();
        for (int i = 0; i < layers; ++i) {
          const double b = boundary[i] + amplitude[i] * std::sin(2 * kPi * x / wavelength[i] + phase[i]);
          if (y >= b) value = echo[i];
          if (i > 0 && std::abs(y - b) < interfaceHalfWidth) value = 170.0;
        }
      }
      row[c] = static_cast<float>(value);
    }
  }
  cv::Mat re(th, tw, CV_32F), im(th, tw, CV_32F);
  cv::RNG cvRng(0x5eedULL * (options_.seed + 1ULL));
  cvRng.fill(re, cv::RNG::NORMAL, 0.0, 1.0);
  cvRng.fill(im, cv::RNG::NORMAL, 0.0, 1.0);
  const double grain = std::max(0.7, 1.2 * scale_);
  cv::GaussianBlur(re, re, cv::Size(), grain);
  cv::GaussianBlur(im, im, cv::Size(), grain);
  cv::Mat speckle;
  cv::magnitude(re, im, speckle);  // Rayleigh
  speckle /= cv::mean(speckle)[0];
  tissue_ = echogenicity.mul(speckle);
}

double NeedleScene::radiusAt(double t) const {
  const double cycle = kMoveSeconds + kPauseSeconds;
  const double tc = std::max(0.0, t);
  const double active = std::floor(tc / cycle) * kMoveSeconds + std::min(std::fmod(tc, cycle), kMoveSeconds);
  return std::min(startRadius_ + speedPx_ * active, maxRadius_);
}

bool NeedleScene::pausedAt(double t) const {
  return std::fmod(std::max(0.0, t), kMoveSeconds + kPauseSeconds) >= kMoveSeconds ||
         radiusAt(t) >= maxRadius_;
}

double NeedleScene::insertionSpeedMm(double t) const {
  return pausedAt(t) ? 0.0 : speedPx_ / true_.p_l;
}

nd::ActuatorFeedback NeedleScene::feedbackAt(double t) const {
  nd::ActuatorFeedback f;
  f.length_mm = (radiusAt(t) - true_.l_off) / true_.p_l;
  f.angle_deg = angleFeedback0_ + kAngleSwayDeg * std::sin(2 * kPi * t / kAngleSwayPeriod);
  return f;
}

Eigen::Vector2d NeedleScene::probeOffset(double t) const {
  // Slow drift plus breathing (4 s period), mostly lateral.
  const double breathing = std::sin(2 * kPi * t / 4.0);
  return scale_ * Eigen::Vector2d(0.8 * t + 3.0 * breathing, 0.3 * t + 1.0 * breathing);
}

namespace {

// The shaft from the entry to the tip every half pixel, bent by the
// curvature (downwards, the tip stays where the kinematics put it).
std::vector<ShaftSample> shaftSamples(const NeedleFrameTruth& truth, double curvature, double dropoutStart,
                                      double dropoutLength) {
  std::vector<ShaftSample> samples;
  const double length = truth.lengthPx;
  if (length <= 0) return samples;
  const Eigen::Vector2d u = (truth.tip - truth.entry) / length;
  const Eigen::Vector2d n(-u.y(), u.x());
  const int count = std::max(2, static_cast<int>(std::ceil(length / 0.5)));
  for (int i = 0; i <= count; ++i) {
    const double s = static_cast<double>(i) / count;
    const double d = s * length;
    const double sag = 0.5 * curvature * length * length * s * (1 - s);
    const double inDropout =
        std::min(smoothStep((d - dropoutStart) / 2.0), smoothStep((dropoutStart + dropoutLength - d) / 2.0));
    samples.push_back({truth.entry + d * u + sag * n, 1.0 - 0.9 * inDropout});
  }
  return samples;
}

// layer = max(layer, amplitude · Gaussian(sigma)) around centre.
void splat(cv::Mat& layer, const Eigen::Vector2d& centre, double sigma, double amplitude) {
  const int reach = static_cast<int>(std::ceil(3 * sigma));
  const int cx = static_cast<int>(std::lround(centre.x())), cy = static_cast<int>(std::lround(centre.y()));
  for (int y = std::max(0, cy - reach); y <= std::min(layer.rows - 1, cy + reach); ++y) {
    auto* row = layer.ptr<float>(y);
    for (int x = std::max(0, cx - reach); x <= std::min(layer.cols - 1, cx + reach); ++x) {
      const double r2 = (x - centre.x()) * (x - centre.x()) + (y - centre.y()) * (y - centre.y());
      const float v = static_cast<float>(amplitude * std::exp(-r2 / (2 * sigma * sigma)));
      row[x] = std::max(row[x], v);
    }
  }
}

}  // namespace

NeedleFrameTruth NeedleScene::truth(int frame) const {
  NeedleFrameTruth truth;
  truth.frame = frame;
  truth.t = frame / options_.fps;
  truth.feedback = feedbackAt(truth.t);
  truth.paused = pausedAt(truth.t);
  truth.probeOffset = probeOffset(truth.t);
  const nd::NeedleLine line = nd::kinematicLine(true_, truth.feedback, entryRow_);
  truth.tip = nd::forwardKinematics(true_, truth.feedback);
  truth.entry = line.entry;
  truth.angleDeg = line.angle / kDegree;
  truth.lengthPx = line.length;
  const double w = options_.width, h = options_.height;
  auto inside = [&](const Eigen::Vector2d& p) {
    return p.x() >= 0 && p.y() >= 0 && p.x() <= w - 1 && p.y() <= h - 1;
  };
  truth.tipVisible = truth.lengthPx > 0 && inside(truth.tip);
  const std::vector<ShaftSample> shaft =
      shaftSamples(truth, options_.curvature / scale_, dropoutStart_, dropoutLength_);
  if (!shaft.empty()) {
    std::size_t shown = 0;
    for (const ShaftSample& s : shaft) shown += (s.visibility >= 0.5 && inside(s.point)) ? 1 : 0;
    truth.visibleFraction = static_cast<double>(shown) / static_cast<double>(shaft.size());
  }
  return truth;
}

cv::Mat NeedleScene::render(int frame) const {
  const NeedleFrameTruth now = truth(frame);
  const int w = options_.width, h = options_.height;
  // The tissue seen at each pixel: moved by the probe, and dragged along the
  // shaft by the recent insertion (relaxing during pauses).
  const double tBefore = std::max(0.0, now.t - kDragMemory);
  const Eigen::Vector2d tipBefore = nd::forwardKinematics(true_, feedbackAt(tBefore));
  const double drag = kDragFraction * (now.tip - tipBefore).norm();
  const double dragSigma = std::max(3.0, 8.0 * scale_);
  const Eigen::Vector2d u =
      now.lengthPx > 0 ? Eigen::Vector2d((now.tip - now.entry) / now.lengthPx) : Eigen::Vector2d(1, 0);
  cv::Mat mapX(h, w, CV_32F), mapY(h, w, CV_32F);
  for (int y = 0; y < h; ++y) {
    auto* mx = mapX.ptr<float>(y);
    auto* my = mapY.ptr<float>(y);
    for (int x = 0; x < w; ++x) {
      Eigen::Vector2d p(x, y);
      if (drag > 0 && now.lengthPx > 0 && y > entryRow_) {
        const Eigen::Vector2d rel = p - now.entry;
        const double along = rel.dot(u);
        const double across = rel.x() * u.y() - rel.y() * u.x();
        double weight = std::exp(-across * across / (2 * dragSigma * dragSigma));
        if (along > now.lengthPx)
          weight *= std::exp(-(along - now.lengthPx) * (along - now.lengthPx) / (2 * dragSigma * dragSigma));
        p -= drag * weight * u;
      }
      p -= now.probeOffset;
      mx[x] = static_cast<float>(p.x() + margin_);
      my[x] = static_cast<float>(p.y() + margin_);
    }
  }
  cv::Mat tissue;
  cv::remap(tissue_, tissue, mapX, mapY, cv::INTER_LINEAR, cv::BORDER_REFLECT_101);

  // The needle: a partly visible shaft, a bright tip, and the comet tail
  // (reverberations, fainter copies deeper down).
  cv::Mat layer = cv::Mat::zeros(h, w, CV_32F);
  const double shaftSigma = std::max(0.7, 1.0 * scale_);
  const double tipSigma = std::max(1.2, 2.5 * scale_);
  const double spacing = std::max(1.5, 3.0 * scale_);
  constexpr int kEchoes = 4;
  for (const ShaftSample& s : shaftSamples(now, options_.curvature / scale_, dropoutStart_, dropoutLength_)) {
    for (int k = 0; k <= kEchoes; ++k)
      splat(layer, s.point + Eigen::Vector2d(0, k * spacing), shaftSigma,
            0.85 * s.visibility * std::pow(0.5, k));
  }
  if (now.lengthPx > 0)
    for (int k = 0; k <= kEchoes; ++k)
      splat(layer, now.tip + Eigen::Vector2d(0, k * spacing), tipSigma, std::pow(0.5, k));

  cv::Mat noise(h, w, CV_32F);
  cv::RNG rng((static_cast<std::uint64_t>(options_.seed) << 32) + static_cast<std::uint64_t>(frame) + 1);
  rng.fill(noise, cv::RNG::NORMAL, 0.0, options_.noiseSigma);
  cv::Mat one = cv::Mat::ones(h, w, CV_32F);
  cv::Mat picture = tissue.mul(one - layer) + 250.0 * layer + noise;
  cv::Mat out;
  picture.convertTo(out, CV_8U);  // saturates
  return out;
}

std::vector<nd::FeedbackSample> NeedleScene::feedbackStream(double duration) const {
  std::vector<nd::FeedbackSample> samples;
  std::seed_seq seedSeq{options_.seed, 2u};
  std::mt19937 rng(seedSeq);
  std::normal_distribution<double> lengthNoise(0.0, options_.lengthNoiseMm),
      angleNoise(0.0, options_.angleNoiseDeg);
  std::uniform_real_distribution<double> jitter(0.0, options_.kinematicsJitter);
  const auto count = static_cast<long>(std::floor(duration * options_.kinematicsRate + 1e-9)) + 1;
  for (long k = 0; k < count; ++k) {
    nd::FeedbackSample s;
    s.tCapture = static_cast<double>(k) / options_.kinematicsRate;
    s.tArrival = s.tCapture + options_.kinematicsDelay + (options_.kinematicsJitter > 0 ? jitter(rng) : 0.0);
    s.feedback = feedbackAt(s.tCapture);
    s.feedback.length_mm += options_.lengthNoiseMm > 0 ? lengthNoise(rng) : 0.0;
    s.feedback.angle_deg += options_.angleNoiseDeg > 0 ? angleNoise(rng) : 0.0;
    samples.push_back(s);
  }
  return samples;
}

}  // namespace strand::eval
