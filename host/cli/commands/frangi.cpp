// strand frangi INPUT OUTPUT [options]
#include <cstdio>

#include "strand/cli/commands.hpp"
#include "strand/error.hpp"
#include "strand/io/image_io.hpp"
#include "strand/segmentation.hpp"

namespace strand::cli {
namespace {

struct FrangiArgs {
  std::optional<std::string> input, output, direction, scaleOut;
  DeviceRequest device;
  FrangiOptions frangi;
  BlurOptions blur;
  int channel = -1;
};

int runFrangi(const FrangiArgs& args) {
  require(args.input && args.output, ErrorCode::InvalidArgument, "frangi",
          "expected INPUT and OUTPUT (strand frangi INPUT OUTPUT.tif [options])");
  const std::string input = *args.input, output = *args.output;
  const FrangiParams params = args.frangi.params();
  const auto blur = args.blur.params();
  io::GreyOptions grey;
  grey.channel = args.channel;
  // Check the outputs before the work, so a typo costs nothing.
  for (const auto& out : {std::optional<std::string>(output), args.direction, args.scaleOut}) {
    if (!out) continue;
    const auto ext =
        out->substr(out->find_last_of('.') == std::string::npos ? out->size() : out->find_last_of('.'));
    require(ext == ".tif" || ext == ".tiff", ErrorCode::InvalidArgument, *out,
            "outputs must be .tif or .tiff files");
  }
  const Image img = io::readGrey(input, grey);
  params.validate(img.width(), img.height());
  if (blur) blur->validate(img.width(), img.height());
  auto backend = openBackend(args.device);
  const SegmentationResult r = segment(*backend, img, params, blur);
  io::writeFloatTiff(output, r.vesselness);
  if (args.direction) io::writeFloatTiff(*args.direction, blur ? r.blurred : r.direction);
  if (args.scaleOut) io::writeFloatTiff(*args.scaleOut, r.scale);
  std::printf("%s: %dx%d on %s (%s)", input.c_str(), img.width(), img.height(), toString(backend->kind()),
              backend->info().name.c_str());
  for (const auto& t : r.timings) std::printf(", %s %.3f ms", t.label.c_str(), t.ms);
  std::printf("\n");
  return 0;
}

}  // namespace

Command addFrangi(CLI::App& strand) {
  CLI::App* app =
      strand.add_subcommand("frangi", "thin-structure segmentation (Frangi vesselness + direction)");
  auto args = std::make_shared<FrangiArgs>();
  addText(*app, "INPUT", args->input, "image: 8- or 16-bit, or float TIFF; colour is reduced by --channel")
      ->type_name("");
  addText(*app, "OUTPUT.tif", args->output, "the vesselness V, a 1-channel float TIFF")->type_name("");
  addBackendOptions(*app, args->device);
  addFrangiOptions(*app, args->frangi);
  addBlurOptions(*app, args->blur);
  addChannelOption(*app, args->channel);
  addText(*app, "--direction", args->direction,
          "write the direction V' (the blurred field with --blur) as a 2-channel float TIFF")
      ->type_name("FILE.tif");
  addText(*app, "--scale-out", args->scaleOut, "write the winning scale per pixel as a float TIFF")
      ->type_name("FILE.tif");
  return {app, [args] { return runFrangi(*args); }};
}

}  // namespace strand::cli
