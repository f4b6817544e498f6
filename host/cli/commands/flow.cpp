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

const std::set<std::string> kFlowOptions{"alpha", "gamma",  "scale", "levels",    "min-size", "outer",
                                         "inner", "solver", "omega", "presmooth", "border"};

FlowParams flowFromArgs(const Args& args) {
  FlowParams p;
  p.alpha = args.number("alpha", p.alpha);
  p.gamma = args.number("gamma", p.gamma);
  p.eta = args.number("scale", p.eta);
  p.levels = args.integer("levels", p.levels);
  p.minLevelSize = args.integer("min-size", p.minLevelSize);
  p.outerIterations = args.integer("outer", p.outerIterations);
  p.innerIterations = args.integer("inner", p.innerIterations);
  p.sorIterations = args.integer("solver", p.sorIterations);
  p.omega = args.number("omega", p.omega);
  p.presmooth = args.number("presmooth", p.presmooth);
  if (auto b = args.value("border")) {
    require(*b == "clamp" || *b == "mirror", ErrorCode::InvalidArgument, "--border",
            "expected clamp or mirror, got '" + *b + "'");
    p.border = *b == "clamp" ? FlowBorder::Clamp : FlowBorder::Mirror;
  }
  p.validate();
  return p;
}

namespace {

bool endsWith(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

}  // namespace

int cmdFlow(int argc, char** argv) {
  Args args(argc, argv, 2, merge({kBackendOptions, kFlowOptions, {"visualize", "channel"}}), {"fallback"});
  require(args.positional().size() == 3, ErrorCode::InvalidArgument, "flow",
          "expected FRAME1 FRAME2 OUT.flo (strand flow FRAME1 FRAME2 OUT.flo [options])");
  const std::string in1 = args.positional()[0], in2 = args.positional()[1], out = args.positional()[2];
  require(endsWith(out, ".flo"), ErrorCode::InvalidArgument, out, "the flow output must be a .flo file");
  const FlowParams params = flowFromArgs(args);
  io::GreyOptions grey;
  grey.channel = args.integer("channel", -1);
  const Image a = io::readGrey(in1, grey), b = io::readGrey(in2, grey);
  require(a.width() == b.width() && a.height() == b.height(), ErrorCode::InvalidImage, "flow",
          "the frames differ in size: " + in1 + " is " + std::to_string(a.width()) + "x" +
              std::to_string(a.height()) + ", " + in2 + " is " + std::to_string(b.width()) + "x" +
              std::to_string(b.height()));
  params.validate(a.width(), a.height());
  auto backend = backendFromArgs(args);
  const auto t0 = std::chrono::steady_clock::now();
  const Image flow = estimateFlow(*backend, a, b, params);
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  io::writeFlo(out, flow);
  if (auto vis = args.value("visualize")) io::writePicture(*vis, io::flowColourWheel(flow));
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

}  // namespace strand::cli
