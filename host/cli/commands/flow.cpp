// strand flow FRAME1 FRAME2 OUT.flo [--backend ...] [flow options] [--visualize OUT.png]
#include <chrono>
#include <cmath>
#include <cstdio>

#include "strand/cli/commands.hpp"
#include "strand/error.hpp"
#include "strand/io/flo_io.hpp"
#include "strand/io/flow_visualize.hpp"
#include "strand/io/image_io.hpp"

namespace strand::cli {
namespace {

bool endsWith(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

struct FlowArgs {
  std::optional<std::string> frame1, frame2, out, visualize;
  DeviceRequest device;
  FlowOptions flow;
  int channel = -1;
};

int runFlow(const FlowArgs& args) {
  require(args.frame1 && args.frame2 && args.out, ErrorCode::InvalidArgument, "flow",
          "expected FRAME1 FRAME2 OUT.flo (strand flow FRAME1 FRAME2 OUT.flo [options])");
  const std::string in1 = *args.frame1, in2 = *args.frame2, out = *args.out;
  require(endsWith(out, ".flo"), ErrorCode::InvalidArgument, out, "the flow output must be a .flo file");
  const FlowParams params = args.flow.params();
  io::GreyOptions grey;
  grey.channel = args.channel;
  const Image a = io::readGrey(in1, grey), b = io::readGrey(in2, grey);
  require(a.width() == b.width() && a.height() == b.height(), ErrorCode::InvalidImage, "flow",
          "the frames differ in size: " + in1 + " is " + std::to_string(a.width()) + "x" +
              std::to_string(a.height()) + ", " + in2 + " is " + std::to_string(b.width()) + "x" +
              std::to_string(b.height()));
  params.validate(a.width(), a.height());
  auto backend = openBackend(args.device);
  const auto t0 = std::chrono::steady_clock::now();
  const Image flow = estimateFlow(*backend, a, b, params);
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  io::writeFlo(out, flow);
  if (args.visualize) io::writePicture(*args.visualize, io::flowColourWheel(flow));
  double sum = 0, peak = 0;
  for (std::size_t i = 0; i < flow.pixelCount(); ++i) {
    const double m = std::hypot(flow.data()[2 * i], flow.data()[2 * i + 1]);
    sum += m;
    peak = std::max(peak, m);
  }
  std::printf("%s -> %s: %dx%d on %s (%s), %.1f ms, mean |w| %.3f px, max %.3f px -> %s\n", in1.c_str(),
              in2.c_str(), a.width(), a.height(), toString(backend->kind()), backend->info().name.c_str(), ms,
              sum / static_cast<double>(flow.pixelCount()), peak, out.c_str());
  return 0;
}

}  // namespace

Command addFlow(CLI::App& strand) {
  CLI::App* app = strand.add_subcommand("flow", "dense Brox 2004 optical flow (u right, v down)");
  auto args = std::make_shared<FlowArgs>();
  addText(*app, "FRAME1", args->frame1, "the first frame")->type_name("");
  addText(*app, "FRAME2", args->frame2, "the second frame, of the same size")->type_name("");
  addText(*app, "OUT.flo", args->out, "the flow from FRAME1 to FRAME2 (Middlebury .flo)")->type_name("");
  addBackendOptions(*app, args->device);
  addChannelOption(*app, args->channel);
  addText(*app, "--visualize", args->visualize, "also write the flow as a colour-wheel picture")
      ->type_name("OUT.png");
  addFlowOptions(*app, args->flow);
  return {app, [args] { return runFlow(*args); }};
}

}  // namespace strand::cli
