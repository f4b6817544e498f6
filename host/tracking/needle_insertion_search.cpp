#include <algorithm>
#include <cmath>
#include <numbers>
#include <numeric>
#include <opencv2/imgproc.hpp>
#include <random>

#include "strand/error.hpp"
#include "strand/tracking/needle/insertion_search.hpp"

namespace strand::tracking::needle {
namespace {

constexpr double kDegree = std::numbers::pi / 180.0;

// The per-pixel median of `frames` (CV_8UC1, one size).
cv::Mat medianImage(const std::vector<const cv::Mat*>& frames) {
  cv::Mat out(frames.front()->size(), CV_8UC1);
  std::vector<unsigned char> v(frames.size());
  const auto mid = static_cast<std::ptrdiff_t>(v.size() / 2);
  for (int r = 0; r < out.rows; ++r)
    for (int c = 0; c < out.cols; ++c) {
      for (std::size_t i = 0; i < frames.size(); ++i) v[i] = frames[i]->at<unsigned char>(r, c);
      std::nth_element(v.begin(), v.begin() + mid, v.end());
      out.at<unsigned char>(r, c) = v[static_cast<std::size_t>(mid)];
    }
  return out;
}

// Both ends of the longest Hough segments of what grew brighter than the background.
std::vector<Eigen::Vector2d> candidateTips(const cv::Mat& grey, const cv::Mat& background, double entryRow,
                                           const InsertionSearchOptions& o) {
  // The probe's motion (drift, breathing) moves the tissue: the background
  // is shifted onto the frame by phase correlation before the difference.
  cv::Mat frameF, backgroundF, aligned;
  grey.convertTo(frameF, CV_32F);
  background.convertTo(backgroundF, CV_32F);
  const cv::Point2d shift = cv::phaseCorrelate(backgroundF, frameF);
  const cv::Mat translation = (cv::Mat_<double>(2, 3) << 1, 0, shift.x, 0, 1, shift.y);
  cv::warpAffine(background, aligned, translation, background.size(), cv::INTER_LINEAR, cv::BORDER_REPLICATE);
  cv::Mat grown;
  cv::subtract(grey, aligned, grown);  // saturates at 0: only what brightened
  cv::GaussianBlur(grown, grown, cv::Size(), o.blurSigma);
  const int skin = std::clamp(static_cast<int>(std::ceil(entryRow)), 0, grown.rows);
  grown.rowRange(0, skin).setTo(0);
  cv::Mat binary;
  cv::threshold(grown, binary, 0, 255, cv::THRESH_BINARY | cv::THRESH_OTSU);
  std::vector<cv::Vec4i> segments;
  cv::HoughLinesP(binary, segments, 1.0, kDegree, 10, o.minSegmentLength, 3.0);
  const auto length = [](const cv::Vec4i& s) { return std::hypot(s[2] - s[0], s[3] - s[1]); };
  std::sort(segments.begin(), segments.end(),
            [&](const cv::Vec4i& a, const cv::Vec4i& b) { return length(a) > length(b); });
  if (segments.size() > static_cast<std::size_t>(o.candidateSegments))
    segments.resize(static_cast<std::size_t>(o.candidateSegments));
  // An end at the image's border is where a line leaves the image, not a tip.
  const auto inside = [&](int x, int y) {
    const int m = o.borderMargin;
    return x >= m && y >= m && x < grey.cols - m && y < grey.rows - m;
  };
  std::vector<Eigen::Vector2d> out;
  for (const cv::Vec4i& s : segments) {
    if (inside(s[0], s[1])) out.emplace_back(s[0], s[1]);
    if (inside(s[2], s[3])) out.emplace_back(s[2], s[3]);
  }
  return out;
}

Eigen::Vector2d unit(double radians) {
  return {std::cos(radians), std::sin(radians)};
}

struct Model {
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  double k = 0.0, thetaOff = 0.0;
  Eigen::Vector2d tip(const ActuatorFeedback& f) const {
    return centre + k * f.length_mm * unit(f.angle_deg * kDegree + thetaOff);
  }
};

// The similarity that maps the feedback's l·(cos θ, sin θ) of two frames to
// their candidate tips; nullopt when the feedback vectors coincide.
std::optional<Model> modelThrough(const ActuatorFeedback& fa, const Eigen::Vector2d& pa,
                                  const ActuatorFeedback& fb, const Eigen::Vector2d& pb) {
  const Eigen::Vector2d va = fa.length_mm * unit(fa.angle_deg * kDegree);
  const Eigen::Vector2d vb = fb.length_mm * unit(fb.angle_deg * kDegree);
  const Eigen::Vector2d w = vb - va, d = pb - pa;
  if (w.norm() < 1e-9 || d.norm() < 1e-9) return std::nullopt;
  Model m;
  m.k = d.norm() / w.norm();
  m.thetaOff = std::atan2(d.y(), d.x()) - std::atan2(w.y(), w.x());
  m.centre = pa - m.k * fa.length_mm * unit(fa.angle_deg * kDegree + m.thetaOff);
  return m;
}

}  // namespace

void InsertionSearchOptions::validate() const {
  require(std::isfinite(backgroundFraction) && backgroundFraction > 0 && backgroundFraction < 1,
          ErrorCode::InvalidArgument, "insertionSearch.backgroundFraction", "must be in (0, 1)");
  require(minBackgroundFrames >= 1, ErrorCode::InvalidArgument, "insertionSearch.minBackgroundFrames",
          "must be >= 1");
  require(std::isfinite(blurSigma) && blurSigma > 0, ErrorCode::InvalidArgument, "insertionSearch.blurSigma",
          "must be > 0 px");
  require(candidateSegments >= 1, ErrorCode::InvalidArgument, "insertionSearch.candidateSegments",
          "must be >= 1");
  require(std::isfinite(minSegmentLength) && minSegmentLength > 0, ErrorCode::InvalidArgument,
          "insertionSearch.minSegmentLength", "must be > 0 px");
  require(borderMargin >= 0, ErrorCode::InvalidArgument, "insertionSearch.borderMargin", "must be >= 0 px");
  require(std::isfinite(tolerance) && tolerance > 0, ErrorCode::InvalidArgument, "insertionSearch.tolerance",
          "must be > 0 px");
  require(std::isfinite(minSweep) && minSweep >= 0, ErrorCode::InvalidArgument, "insertionSearch.minSweep",
          "must be >= 0 px");
  require(iterations >= 1, ErrorCode::InvalidArgument, "insertionSearch.iterations", "must be >= 1");
}

InsertionSearchResult searchInsertion(const std::vector<cv::Mat>& frames,
                                      const std::vector<ActuatorFeedback>& feedback, double entryRow,
                                      int minVotes, const InsertionSearchOptions& o) {
  o.validate();
  require(frames.size() == feedback.size() && !frames.empty(), ErrorCode::InvalidArgument, "insertion search",
          "needs frames, each with its feedback");
  for (const cv::Mat& f : frames)
    require(f.type() == CV_8UC1 && f.size() == frames.front().size(), ErrorCode::InvalidImage,
            "insertion search", "frames must be CV_8UC1 of one size");
  InsertionSearchResult result;
  const std::size_t n = frames.size();
  result.tips.assign(n, std::nullopt);

  std::vector<std::size_t> byLength(n);
  std::iota(byLength.begin(), byLength.end(), std::size_t{0});
  std::stable_sort(byLength.begin(), byLength.end(), [&](std::size_t a, std::size_t b) {
    return feedback[a].length_mm < feedback[b].length_mm;
  });
  const auto nBackground = std::clamp<std::size_t>(
      static_cast<std::size_t>(std::ceil(o.backgroundFraction * static_cast<double>(n))),
      static_cast<std::size_t>(o.minBackgroundFrames), n);
  std::vector<const cv::Mat*> shortest;
  for (std::size_t i = 0; i < nBackground; ++i) shortest.push_back(&frames[byLength[i]]);
  const cv::Mat background = medianImage(shortest);

  std::vector<std::vector<Eigen::Vector2d>> candidates(n);
  std::vector<std::size_t> withCandidates;
  for (std::size_t i = 0; i < n; ++i) {
    candidates[i] = candidateTips(frames[i], background, entryRow, o);
    if (!candidates[i].empty()) withCandidates.push_back(i);
  }
  if (withCandidates.size() < 2) {
    result.reason = "nothing grew brighter than the background in " +
                    std::to_string(n - withCandidates.size()) + " of " + std::to_string(n) + " frames";
    return result;
  }
  double lo = 1e300, hi = -1e300;
  for (std::size_t i : withCandidates) {
    lo = std::min(lo, feedback[i].length_mm);
    hi = std::max(hi, feedback[i].length_mm);
  }

  // Votes of a model: each frame's nearest candidate within tolerance, the
  // MSAC score (1 − d²/tol²) summed so that closer fits win ties.
  const auto vote = [&](const Model& m, std::vector<std::optional<Eigen::Vector2d>>* tips) {
    double score = 0.0;
    int votes = 0;
    for (std::size_t i : withCandidates) {
      const Eigen::Vector2d predicted = m.tip(feedback[i]);
      double best = o.tolerance;
      const Eigen::Vector2d* chosen = nullptr;
      for (const Eigen::Vector2d& c : candidates[i]) {
        const double d = (c - predicted).norm();
        if (d < best) {
          best = d;
          chosen = &c;
        }
      }
      if (!chosen) continue;
      ++votes;
      score += 1.0 - best * best / (o.tolerance * o.tolerance);
      if (tips) (*tips)[i] = *chosen;
    }
    return std::pair{score, votes};
  };
  // A needle enters the tissue: the tip moves at least minSweep px over the
  // lengths seen and lies below the skin at the longest.
  const auto plausible = [&](const Model& m) {
    const ActuatorFeedback shortF{lo, feedback[withCandidates.front()].angle_deg};
    const ActuatorFeedback longF{hi, feedback[withCandidates.back()].angle_deg};
    return m.k * (hi - lo) >= o.minSweep && m.tip(longF).y() > entryRow &&
           m.tip(longF).y() >= m.tip(shortF).y();
  };

  std::mt19937 rng(o.seed);
  std::uniform_int_distribution<std::size_t> pickFrame(0, withCandidates.size() - 1);
  std::optional<Model> best;
  double bestScore = -1.0;
  const double minSpread = 0.25 * (hi - lo);
  for (int it = 0; it < o.iterations; ++it) {
    const std::size_t a = withCandidates[pickFrame(rng)], b = withCandidates[pickFrame(rng)];
    if (std::abs(feedback[a].length_mm - feedback[b].length_mm) < std::max(minSpread, 1e-9)) continue;
    std::uniform_int_distribution<std::size_t> pickA(0, candidates[a].size() - 1),
        pickB(0, candidates[b].size() - 1);
    const auto m =
        modelThrough(feedback[a], candidates[a][pickA(rng)], feedback[b], candidates[b][pickB(rng)]);
    if (!m || !plausible(*m)) continue;
    const double score = vote(*m, nullptr).first;
    if (score > bestScore) {
      bestScore = score;
      best = m;
    }
  }
  if (!best) {
    result.reason = "no line's tip advances with the feedback length into the tissue";
    return result;
  }
  result.votes = vote(*best, &result.tips).second;
  result.centre = best->centre;
  result.k = best->k;
  result.thetaOffRad = best->thetaOff;
  result.found = result.votes >= minVotes;
  if (!result.found)
    result.reason = "the best line whose tip advances with the feedback length is in " +
                    std::to_string(result.votes) + " of " + std::to_string(n) + " frames, needs " +
                    std::to_string(minVotes);
  return result;
}

}  // namespace strand::tracking::needle
