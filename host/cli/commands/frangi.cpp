// strand frangi INPUT OUTPUT [options]
#include <cstdio>

#include "strand/cli/commands.hpp"
#include "strand/error.hpp"
#include "strand/io/image_io.hpp"
#include "strand/segmentation.hpp"

namespace strand::cli {

int cmdFrangi(int argc, char** argv) {
  Args args(argc, argv, 2, merge({kBackendOptions, kFrangiOptions, {"direction", "scale-out"}}),
            kFrangiFlags);
  require(args.positional().size() == 2, ErrorCode::InvalidArgument, "frangi",
          "expected INPUT and OUTPUT (strand frangi INPUT OUTPUT.tif [options])");
  const std::string input = args.positional()[0], output = args.positional()[1];
  const FrangiParams params = frangiFromArgs(args);
  const auto blur = blurFromArgs(args);
  io::GreyOptions grey;
  grey.channel = args.integer("channel", -1);
  // Check the outputs before the work, so a typo costs nothing.
  for (const auto& out :
       {std::optional<std::string>(output), args.value("direction"), args.value("scale-out")}) {
    if (!out) continue;
    const auto ext =
        out->substr(out->find_last_of('.') == std::string::npos ? out->size() : out->find_last_of('.'));
    require(ext == ".tif" || ext == ".tiff", ErrorCode::InvalidArgument, *out,
            "outputs must be .tif or .tiff files");
  }
  const Image img = io::readGrey(input, grey);
  params.validate(img.width(), img.height());
  if (blur) blur->validate(img.width(), img.height());
  auto backend = backendFromArgs(args);
  const SegmentationResult r = segment(*backend, img, params, blur);
  io::writeFloatTiff(output, r.vesselness);
  if (auto d = args.value("direction")) io::writeFloatTiff(*d, blur ? r.blurred : r.direction);
  if (auto s = args.value("scale-out")) io::writeFloatTiff(*s, r.scale);
  std::printf("%s: %dx%d on %s (%s)", input.c_str(), img.width(), img.height(), toString(backend->kind()),
              backend->info().name.c_str());
  for (const auto& t : r.timings) std::printf(", %s %.3f ms", t.label.c_str(), t.ms);
  std::printf("\n");
  return 0;
}

}  // namespace strand::cli
