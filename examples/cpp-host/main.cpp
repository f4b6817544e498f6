// frangi_file <picture> [--write-test-picture]: reads any picture OpenCV
// reads with strand::io (grey, [0,1]), runs Frangi on the cpu backend and
// prints the largest vesselness. With --write-test-picture it first writes a
// 128x96 PNG with a dark diagonal line to <picture>.
#include <strand/device.hpp>
#include <strand/frangi.hpp>
#include <strand/io/image_io.hpp>
#include <strand/pipeline.hpp>

#include <algorithm>
#include <cstdio>
#include <exception>
#include <opencv2/core.hpp>
#include <string>

namespace {

void writeTestPicture(const std::string& path) {
  cv::Mat picture(96, 128, CV_8UC1, cv::Scalar(200));
  for (int x = 0; x < 128; ++x) {
    const int y = x * 3 / 4;
    for (int dy = -1; dy <= 1; ++dy)
      if (y + dy >= 0 && y + dy < 96) picture.at<unsigned char>(y + dy, x) = 40;
  }
  strand::io::writePicture(path, picture);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: frangi_file <picture> [--write-test-picture]\n");
    return 2;
  }
  try {
    const std::string path = argv[1];
    if (argc > 2 && std::string(argv[2]) == "--write-test-picture") writeTestPicture(path);
    const strand::Image image = strand::io::readGrey(path);

    strand::DeviceRequest request;
    request.backend = "cpu";
    const auto backend = strand::createBackend(request);
    strand::PipelineOptions options;
    options.readback = {"vesselness"};
    strand::Pipeline pipeline(*backend, image.width(), image.height(), options);
    strand::FrangiParams params;
    params.sigmas = {1.5f, 3.0f};
    params.polarity = strand::Polarity::Dark;
    params.cAuto = true;
    pipeline.add(strand::makeFrangiStage(params));

    const strand::Image v = pipeline.wait(pipeline.submit(image)).outputs.at("vesselness");
    const float peak = *std::max_element(v.data(), v.data() + v.pixelCount());
    std::printf("%s: %dx%d, largest vesselness %.4f\n", path.c_str(), image.width(), image.height(), peak);
    return peak > 0.1f ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "frangi_file: %s\n", e.what());
    return 1;
  }
}
