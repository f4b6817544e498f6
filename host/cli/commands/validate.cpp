// strand validate [--backend B|all] [--device D] [--input IMAGE] [stage options]
//                 [--tolerance-scale S] [--json]: every stage on a backend
// against the cpu reference, with the documented tolerances
// (strand/eval/tolerances.hpp, docs/validation.md).
// Exit codes: 0 every stage passes, 3 a stage fails, 2 bad input (an
// explicitly requested backend that is unavailable too), 1 internal failure.
#include <algorithm>
#include <cstdio>

#include "strand/cli/commands.hpp"
#include "strand/error.hpp"
#include "strand/eval/backend_validation.hpp"
#include "strand/io/image_io.hpp"
#include "strand/io/input.hpp"
#include "strand/io/json.hpp"

namespace strand::cli {
namespace {

struct ValidateArgs {
  DeviceRequest device;
  std::optional<std::string> input;
  std::string size = "128x96";
  FrangiOptions frangi;
  BlurOptions blur;
  FlowOptions flow;
  int channel = -1;
  float toleranceScale = 1.0f;
  bool json = false;
};

eval::ValidationInputs readInputs(const ValidateArgs& args) {
  if (!args.input) {
    const auto [w, h] = parseSize(args.size);
    require(w >= 16 && h >= 16, ErrorCode::InvalidArgument, "--size", "must be at least 16x16");
    return eval::syntheticValidationInputs(w, h);
  }
  const io::Input in = io::resolveInput(*args.input);
  require(in.kind == io::InputKind::Image, ErrorCode::InvalidArgument, *args.input,
          std::string("validate takes one image (this input is: ") + io::toString(in.kind) + ")");
  io::GreyOptions grey;
  grey.channel = args.channel;
  return eval::validationInputs(io::readGrey(in.files.front(), grey), *args.input);
}

eval::ValidationParams stageParams(const ValidateArgs& args) {
  eval::ValidationParams p;
  p.frangi = args.frangi.params();
  if (const auto blur = args.blur.params()) {
    p.blurSigma = blur->sigma;
    // --blur-mode picks one mode; without it both run.
    if (args.blur.mode) p.blurModes = {blur->mode};
  }
  p.flow = args.flow.params();
  // The float's decimal spelling: 1e-9, not 9.99999972e-10.
  p.toleranceScale = io::jsonFloat(args.toleranceScale);
  return p;
}

// A backend to validate, or why it is skipped.
struct Target {
  BackendKind kind = BackendKind::Cpu;
  std::unique_ptr<Backend> backend;
  std::string skipped;
};

// The one backend asked for (unavailable: BackendUnavailable, exit 2), or
// with "all" every backend, those without a device skipped with the reason.
std::vector<Target> openTargets(const DeviceRequest& request) {
  std::vector<Target> out;
  if (request.backend != "all") {
    Target t;
    t.backend = openBackend(request);
    t.kind = t.backend->kind();
    out.push_back(std::move(t));
    return out;
  }
  for (BackendKind kind : {BackendKind::Cpu, BackendKind::Vulkan, BackendKind::OpenCL}) {
    DeviceRequest one = request;
    one.backend = toString(kind);
    one.allowFallback = false;
    Target t;
    t.kind = kind;
    try {
      t.backend = createBackend(one);
    } catch (const Error& e) {
      if (e.code() != ErrorCode::BackendUnavailable) throw;
      t.skipped = oneLine(e.what());
    }
    out.push_back(std::move(t));
  }
  const bool none = std::all_of(out.begin(), out.end(), [](const Target& t) { return !t.backend; });
  require(!none, ErrorCode::BackendUnavailable, "--backend all",
          "no backend has a device" + (request.device.empty() ? "" : " matching '" + request.device + "'") +
              ": " + out.front().skipped);
  return out;
}

int runValidate(const ValidateArgs& args) {
  const eval::ValidationParams params = stageParams(args);
  eval::ValidationInputs inputs = readInputs(args);
  const std::vector<Target> targets = openTargets(args.device);
  const eval::BackendValidator validator(std::move(inputs), params);
  std::vector<eval::BackendValidation> results;
  bool pass = true;
  for (const Target& t : targets) {
    if (!t.backend) {
      eval::BackendValidation skipped;
      skipped.backend = t.kind;
      skipped.skipped = true;
      skipped.reason = t.skipped;
      results.push_back(std::move(skipped));
      continue;
    }
    results.push_back(validator.validate(*t.backend));
    pass = pass && results.back().pass();
  }
  if (args.json) {
    io::Json j;
    const Image& img = validator.inputs().image;
    j["input"] = {{"source", validator.inputs().source}, {"width", img.width()}, {"height", img.height()}};
    j["tolerance_scale"] = params.toleranceScale;
    io::Json list = io::Json::array();
    for (const auto& r : results) list.push_back(r.toJson());
    j["backends"] = std::move(list);
    j["pass"] = pass;
    std::printf("%s\n", io::dumpJson(j, 2).c_str());
  } else {
    const Image& img = validator.inputs().image;
    std::printf("strand validate: every stage against the cpu reference on %s %dx%d (tolerance scale %g)\n\n",
                validator.inputs().source.c_str(), img.width(), img.height(), params.toleranceScale);
    for (const auto& r : results) std::printf("%s\n", r.table().c_str());
    std::printf("%s\n", pass ? "pass" : "FAIL");
  }
  return pass ? 0 : kExitCheckFailed;
}

}  // namespace

Command addValidate(CLI::App& strand) {
  CLI::App* app = strand.add_subcommand(
      "validate", "every stage on a backend against the cpu reference, with the documented tolerances");
  auto args = std::make_shared<ValidateArgs>();
  args->device.backend = "all";
  addBackendOptions(*app, args->device);
  app->get_option("--backend")
      ->description("cpu, vulkan, opencl, auto, or all: every backend, skipping those without a device")
      ->default_str("all");
  addText(*app, "--input", args->input,
          "a grey or colour image to run the stages on (default: the synthetic suture scene)")
      ->type_name("IMAGE");
  addText(*app, "--size", args->size, "the synthetic scene's size, without --input")->type_name("WxH");
  addChannelOption(*app, args->channel);
  addMaxPixelsOption(*app);
  addFrangiOptions(*app, args->frangi);
  addBlurOptions(*app, args->blur);
  addFlowOptions(*app, args->flow);
  addFloat(*app, "--tolerance-scale", args->toleranceScale,
           "multiply every tolerance by S (S < 1 is stricter; to check that the check can fail)")
      ->type_name("S");
  app->add_flag("--json", args->json,
                "print one JSON object: per-stage records, devices and the overall result");
  app->footer(
      "exit codes: 0 every stage passes, 3 a stage fails, 2 bad input or a requested backend is "
      "unavailable, 1 internal failure");
  return {app, [args] { return runValidate(*args); }};
}

}  // namespace strand::cli
