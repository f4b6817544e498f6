// Frangi vesselness of a generated 128x96 image with one bright horizontal
// line, on the cpu backend, through a Pipeline. Prints the mean vesselness on
// the line and next to it; exits 1 unless the line stands out.
#include <strand/device.hpp>
#include <strand/error.hpp>
#include <strand/frangi.hpp>
#include <strand/pipeline.hpp>
#include <strand/version.hpp>

#include <cstdio>
#include <exception>

namespace {

constexpr int kWidth = 128;
constexpr int kHeight = 96;
constexpr int kLineRow = 48;

double meanOfRow(const strand::Image& image, int y) {
  double sum = 0.0;
  for (int x = 0; x < image.width(); ++x) sum += image.at(x, y);
  return sum / image.width();
}

}  // namespace

int main() {
  try {
    strand::Image image(kWidth, kHeight, 1, 0.1f);
    for (int y = kLineRow - 1; y <= kLineRow + 1; ++y)
      for (int x = 0; x < kWidth; ++x) image.at(x, y) = 0.9f;

    strand::DeviceRequest request;
    request.backend = "cpu";
    const auto backend = strand::createBackend(request);

    strand::PipelineOptions options;
    options.readback = {"vesselness"};
    strand::Pipeline pipeline(*backend, kWidth, kHeight, options);
    strand::FrangiParams params;
    params.sigmas = {1.5f, 3.0f};
    params.cAuto = true;
    pipeline.add(strand::makeFrangiStage(params));

    const strand::FrameResult result = pipeline.wait(pipeline.submit(image));
    const strand::Image& v = result.outputs.at("vesselness");
    const double on = meanOfRow(v, kLineRow);
    const double off = meanOfRow(v, kLineRow + 20);
    std::printf("strand %s: mean vesselness on the line %.4f, 20 px away %.4f\n", strand::version(), on, off);
    return on > 0.1 && on > 10.0 * off ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "frangi_line: %s\n", e.what());
    return 1;
  }
}
