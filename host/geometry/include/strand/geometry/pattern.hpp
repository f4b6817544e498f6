// Calibration patterns: their points in the pattern frame and their
// detection in images (OpenCV's chessboard and symmetric circle-grid
// finders).
//
// A W x H pattern has W points per row and H rows (OpenCV's patternSize):
// inner corners of a (W+1) x (H+1)-square chessboard, or circle centres.
// Point k = j W + i sits at (i s, j s, 0) in the pattern frame (s the square
// size / circle spacing, in mm), which is also the detection order.
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace strand::geometry {

enum class PatternKind { Chessboard, Circles };

struct PatternSpec {
  PatternKind kind = PatternKind::Chessboard;
  cv::Size grid{9, 6};          // points per row x rows
  double spacing = 25;          // square size or circle pitch (mm)
  double circleDiameter = 0.5;  // circles only: diameter as a fraction of spacing (rendering)
};

// "chessboard" | "circles"; throws InvalidArgument otherwise.
PatternKind parsePatternKind(const std::string& text);
const char* toString(PatternKind kind);
// "9x6" -> {9, 6}; throws InvalidArgument naming `what`.
cv::Size parseGrid(const std::string& text, const std::string& what);
// Grid at least 2x2 (chessboard 3x3: OpenCV's finder needs it), spacing > 0.
void validatePattern(const PatternSpec& pattern);
// A validated pattern from its command-line text: the kind's name, the
// "WxH" grid and the spacing in mm; gridOption and spacingOption name the
// options in the errors.
PatternSpec patternFromText(const std::string& kind, const std::string& grid, double spacing,
                            const std::string& gridOption, const std::string& spacingOption);

std::vector<Eigen::Vector3d> patternPoints(const PatternSpec& pattern);
std::vector<cv::Point3f> patternPointsCv(const PatternSpec& pattern);

// Detects the pattern in an 8-bit image (grey or colour); chessboard corners
// are refined by cornerSubPix. With canonicalOrder, the order is made to run
// left to right along rows and top to bottom along columns in the image, so
// that two cameras looking at the board from similar directions label it
// alike. Returns false and says why when the pattern is not found.
bool detectPattern(const cv::Mat& image, const PatternSpec& pattern, std::vector<Eigen::Vector2d>* points,
                   std::string* why, bool canonicalOrder = true);

// The relabellings of a W x H grid that map it onto itself: identity,
// flip along rows, flip along columns, half turn, and for W == H the four
// with a transpose. labelling(k)[i] is the detected index that point i takes.
std::vector<std::vector<int>> gridSymmetries(cv::Size grid);

}  // namespace strand::geometry
