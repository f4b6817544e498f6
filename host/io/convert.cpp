#include "strand/io/convert.hpp"

#include <opencv2/imgproc.hpp>
#include <string>

#include "strand/error.hpp"

namespace strand::io {

Image toGrey(const cv::Mat& frame, const GreyOptions& options) {
  const std::string ctx = "input image";
  require(!frame.empty(), ErrorCode::InvalidImage, ctx, "image is empty");
  const int depth = frame.depth();
  require(depth == CV_8U || depth == CV_16U || depth == CV_32F, ErrorCode::InvalidImage, ctx,
          "unsupported pixel type " + cv::typeToString(frame.type()) + " (expected 8-bit, 16-bit or float)");
  const int ch = frame.channels();
  require(ch == 1 || ch == 3 || ch == 4, ErrorCode::InvalidImage, ctx,
          "unsupported channel count " + std::to_string(ch) + " (expected 1, 3 or 4)");
  require(options.channel >= -1 && options.channel < ch, ErrorCode::InvalidArgument, ctx,
          "channel " + std::to_string(options.channel) + " does not exist in a " + std::to_string(ch) +
              "-channel image");
  const double scale = depth == CV_8U ? 1.0 / 255.0 : depth == CV_16U ? 1.0 / 65535.0 : 1.0;
  cv::Mat f;
  frame.convertTo(f, CV_MAKETYPE(CV_32F, ch), scale);
  cv::Mat grey;
  if (ch == 1) {
    grey = f;
  } else if (options.channel >= 0) {
    cv::extractChannel(f, grey, options.channel);
  } else {
    cv::cvtColor(f, grey, ch == 3 ? cv::COLOR_BGR2GRAY : cv::COLOR_BGRA2GRAY);
  }
  Image out = fromMat(grey);
  validateImage(out, 1, ctx);
  return out;
}

cv::Mat toMat(const Image& image) {
  require(!image.empty(), ErrorCode::InvalidImage, "toMat", "image is empty");
  cv::Mat m(image.height(), image.width(), CV_MAKETYPE(CV_32F, image.channels()),
            const_cast<float*>(image.data()));
  return m.clone();
}

Image fromMat(const cv::Mat& floatMat) {
  require(!floatMat.empty(), ErrorCode::InvalidImage, "fromMat", "image is empty");
  require(floatMat.depth() == CV_32F, ErrorCode::InvalidImage, "fromMat", "expected a float matrix");
  Image out(floatMat.cols, floatMat.rows, floatMat.channels());
  cv::Mat view(floatMat.rows, floatMat.cols, floatMat.type(), out.data());
  floatMat.copyTo(view);
  return out;
}

}  // namespace strand::io
