#include "strand/io/image_io.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "strand/error.hpp"
#include "strand/io/checked_file.hpp"
#include "strand/io/float_tiff.hpp"
#include "strand/io/image_header.hpp"
#include "strand/io/library_messages.hpp"

namespace strand::io {

Image readGrey(const std::string& path, const GreyOptions& options) {
  checkImageFile(path);
  const cv::Mat m = decodeImageFile(path, cv::IMREAD_UNCHANGED);
  // Formats whose header is not read before decoding are capped here.
  requireWithinPixelCap(static_cast<std::uint64_t>(m.cols), static_cast<std::uint64_t>(m.rows), path);
  return toGrey(m, options);
}

namespace {
void writeMat(const std::string& path, const cv::Mat& m) {
  // Encoded in memory and written with every step checked: cv::imwrite
  // reports success on a full disk.
  const std::string ext = std::filesystem::path(path).extension().string();
  require(!ext.empty(), ErrorCode::InvalidArgument, path, "no file extension to choose the image format");
  std::vector<unsigned char> bytes;
  bool ok = false;
  try {
    ok = cv::imencode(ext, m, bytes);
  } catch (const cv::Exception& e) {
    throw Error(ErrorCode::Io, path, std::string("cannot encode: ") + e.what());
  }
  require(ok, ErrorCode::Io, path, "cannot encode the image as " + ext);
  writeFileChecked(path, bytes.data(), bytes.size());
}
}  // namespace

void writeFloatTiff(const std::string& path, const Image& image) {
  require(image.channels() == 1 || image.channels() == 2, ErrorCode::InvalidImage, path,
          "only 1- or 2-channel float images are written as TIFF");
  const std::string ext = std::filesystem::path(path).extension().string();
  require(ext == ".tif" || ext == ".tiff", ErrorCode::InvalidArgument, path,
          "float output must be a .tif or .tiff file");
  writeFloatTiffFile(path, image);
}

void writePicture(const std::string& path, const cv::Mat& picture) {
  writeMat(path, picture);
}

cv::Mat directionPicture(const Image& direction) {
  require(direction.channels() == 2, ErrorCode::InvalidImage, "directionPicture", "expected 2 channels");
  const int w = direction.width(), h = direction.height();
  std::vector<float> mags;
  mags.reserve(direction.pixelCount());
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) mags.push_back(std::hypot(direction.at(x, y, 0), direction.at(x, y, 1)));
  std::vector<float> sorted = mags;
  const std::size_t k =
      std::min(sorted.size() - 1, static_cast<std::size_t>(0.995 * static_cast<double>(sorted.size())));
  std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(k), sorted.end());
  const float top = sorted[k] > 0 ? sorted[k] : 1.0f;
  cv::Mat hsv(h, w, CV_8UC3);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      double ang = std::atan2(direction.at(x, y, 1), direction.at(x, y, 0)) * 180.0 / 3.14159265358979;
      if (ang < 0) ang += 180.0;
      if (ang >= 180.0) ang -= 180.0;
      const float m = std::min(1.0f, mags[static_cast<std::size_t>(y) * w + x] / top);
      // OpenCV 8-bit hue spans 0..179 for 0..358 degrees: orientation in
      // 0..180 maps to the whole colour circle.
      hsv.at<cv::Vec3b>(y, x) =
          cv::Vec3b(static_cast<unsigned char>(ang), 255, static_cast<unsigned char>(255 * m));
    }
  }
  cv::Mat bgr;
  cv::cvtColor(hsv, bgr, cv::COLOR_HSV2BGR);
  return bgr;
}

}  // namespace strand::io
