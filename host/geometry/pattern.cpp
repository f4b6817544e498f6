#include "strand/geometry/pattern.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/calib3d.hpp>
#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>

#include "strand/error.hpp"

namespace strand::geometry {

PatternKind parsePatternKind(const std::string& text) {
  if (text == "chessboard") return PatternKind::Chessboard;
  if (text == "circles") return PatternKind::Circles;
  throw Error(ErrorCode::InvalidArgument, "--pattern", "expected chessboard or circles, got '" + text + "'");
}

const char* toString(PatternKind kind) {
  return kind == PatternKind::Chessboard ? "chessboard" : "circles";
}

cv::Size parseGrid(const std::string& text, const std::string& what) {
  const std::size_t x = text.find('x');
  auto number = [&](const std::string& s) {
    char* end = nullptr;
    const long v = std::strtol(s.c_str(), &end, 10);
    require(!s.empty() && end && *end == '\0' && v > 0 && v < 10000, ErrorCode::InvalidArgument, what,
            "expected WxH with positive integers, got '" + text + "'");
    return static_cast<int>(v);
  };
  require(x != std::string::npos, ErrorCode::InvalidArgument, what, "expected WxH, got '" + text + "'");
  return {number(text.substr(0, x)), number(text.substr(x + 1))};
}

void validatePattern(const PatternSpec& p) {
  const int minSide = p.kind == PatternKind::Chessboard ? 3 : 2;
  require(p.grid.width >= minSide && p.grid.height >= minSide, ErrorCode::InvalidArgument, "pattern",
          std::string(toString(p.kind)) + " grid must be at least " + std::to_string(minSide) + "x" +
              std::to_string(minSide) + ", got " + std::to_string(p.grid.width) + "x" +
              std::to_string(p.grid.height));
  require(std::isfinite(p.spacing) && p.spacing > 0, ErrorCode::InvalidArgument, "pattern",
          "square size / spacing must be > 0");
  require(p.circleDiameter > 0 && p.circleDiameter < 1, ErrorCode::InvalidArgument, "pattern",
          "circle diameter must be in (0, 1) of the spacing");
}

std::vector<Eigen::Vector3d> patternPoints(const PatternSpec& p) {
  std::vector<Eigen::Vector3d> out;
  for (int j = 0; j < p.grid.height; ++j)
    for (int i = 0; i < p.grid.width; ++i) out.emplace_back(i * p.spacing, j * p.spacing, 0.0);
  return out;
}

std::vector<cv::Point3f> patternPointsCv(const PatternSpec& p) {
  std::vector<cv::Point3f> out;
  for (const auto& q : patternPoints(p)) out.emplace_back(float(q.x()), float(q.y()), float(q.z()));
  return out;
}

std::vector<std::vector<int>> gridSymmetries(cv::Size grid) {
  const int W = grid.width, H = grid.height;
  std::vector<std::vector<int>> out;
  const int variants = (W == H) ? 8 : 4;
  for (int v = 0; v < variants; ++v) {
    std::vector<int> perm(static_cast<std::size_t>(W * H));
    for (int j = 0; j < H; ++j) {
      for (int i = 0; i < W; ++i) {
        int a = (v & 1) ? W - 1 - i : i;
        int b = (v & 2) ? H - 1 - j : j;
        if (v & 4) std::swap(a, b);  // W == H only
        perm[static_cast<std::size_t>(j * W + i)] = b * W + a;
      }
    }
    out.push_back(std::move(perm));
  }
  return out;
}

namespace {

void canonicalize(std::vector<Eigen::Vector2d>& pts, cv::Size grid) {
  const int W = grid.width, H = grid.height;
  double best = -std::numeric_limits<double>::infinity();
  std::vector<Eigen::Vector2d> bestPts;
  for (const auto& perm : gridSymmetries(grid)) {
    std::vector<Eigen::Vector2d> q(pts.size());
    for (std::size_t k = 0; k < pts.size(); ++k) q[k] = pts[static_cast<std::size_t>(perm[k])];
    const Eigen::Vector2d r = q[static_cast<std::size_t>(W - 1)] - q[0];
    const Eigen::Vector2d c = q[static_cast<std::size_t>((H - 1) * W)] - q[0];
    const double score = r.x() / (r.norm() + 1e-12) + c.y() / (c.norm() + 1e-12);
    if (score > best + 1e-9) {
      best = score;
      bestPts = std::move(q);
    }
  }
  pts = std::move(bestPts);
}

}  // namespace

bool detectPattern(const cv::Mat& image, const PatternSpec& p, std::vector<Eigen::Vector2d>* points,
                   std::string* why, bool canonicalOrder) {
  validatePattern(p);
  require(!image.empty(), ErrorCode::InvalidImage, "pattern detection", "image is empty");
  require(image.depth() == CV_8U, ErrorCode::InvalidImage, "pattern detection", "expected an 8-bit image");
  cv::Mat grey;
  if (image.channels() == 1) {
    grey = image;
  } else {
    cv::cvtColor(image, grey, image.channels() == 4 ? cv::COLOR_BGRA2GRAY : cv::COLOR_BGR2GRAY);
  }
  std::vector<cv::Point2f> found;
  bool ok = false;
  try {
    if (p.kind == PatternKind::Chessboard) {
      ok = cv::findChessboardCorners(grey, p.grid, found,
                                     cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE);
      if (ok) {
        // Window about a third of the corner spacing: large enough to average
        // noise, small enough to keep one corner per window.
        double minSpacing = std::numeric_limits<double>::infinity();
        for (int j = 0; j < p.grid.height; ++j)
          for (int i = 0; i + 1 < p.grid.width; ++i)
            minSpacing = std::min<double>(minSpacing, cv::norm(found[std::size_t(j * p.grid.width + i + 1)] -
                                                               found[std::size_t(j * p.grid.width + i)]));
        const int half = std::clamp(static_cast<int>(minSpacing * 0.35), 2, 10);
        cv::cornerSubPix(grey, found, cv::Size(half, half), cv::Size(-1, -1),
                         cv::TermCriteria(cv::TermCriteria::EPS | cv::TermCriteria::COUNT, 100, 1e-4));
      }
    } else {
      // The default blob detector drops blobs over 5000 px; allow large circles.
      cv::SimpleBlobDetector::Params bp;
      bp.minArea = 8;
      bp.maxArea = static_cast<float>(0.05 * grey.total());
      bp.minDistBetweenBlobs = 3;
      ok = cv::findCirclesGrid(grey, p.grid, found, cv::CALIB_CB_SYMMETRIC_GRID,
                               cv::SimpleBlobDetector::create(bp));
    }
  } catch (const cv::Exception& e) {
    if (why) *why = std::string("OpenCV pattern finder failed: ") + e.err;
    return false;
  }
  if (!ok || found.size() != static_cast<std::size_t>(p.grid.area())) {
    if (why) {
      *why = std::string(toString(p.kind)) + " " + std::to_string(p.grid.width) + "x" +
             std::to_string(p.grid.height) + " not found";
    }
    return false;
  }
  points->clear();
  for (const auto& f : found) points->emplace_back(f.x, f.y);
  if (canonicalOrder) canonicalize(*points, p.grid);
  return true;
}

PatternSpec patternFromText(const std::string& kind, const std::string& grid, double spacing,
                            const std::string& gridOption, const std::string& spacingOption) {
  PatternSpec pattern;
  pattern.kind = parsePatternKind(kind);
  pattern.grid = parseGrid(grid, gridOption);
  pattern.spacing = spacing;
  require(pattern.spacing > 0, ErrorCode::InvalidArgument, spacingOption, "must be > 0");
  validatePattern(pattern);
  return pattern;
}

}  // namespace strand::geometry
