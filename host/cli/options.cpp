// The option groups several commands share, defined once.
#include <charconv>
#include <cstdint>
#include <cstdio>
#include <filesystem>

#include "strand/cli/commands.hpp"
#include "strand/device.hpp"
#include "strand/error.hpp"
#include "strand/io/image_header.hpp"
#include "strand/io/input.hpp"
#include "strand/stage_registry.hpp"

namespace strand::cli {
namespace {

const ParamDoc& stageParam(const std::string& stage, const std::string& name) {
  for (const ParamDoc& p : findStage(stage).params) {
    if (p.name == name) return p;
  }
  throw Error(ErrorCode::Internal, stage, "the stage registry documents no parameter '" + name + "'");
}

// The option's help and default are the stage parameter's, so --help and
// `strand info` print the same documentation.
CLI::Option* documented(CLI::Option* opt, const std::string& stage, const std::string& param,
                        const std::string& more = "") {
  const ParamDoc& doc = stageParam(stage, param);
  return opt->description(doc.help + more)->default_str(doc.defaultValue);
}

}  // namespace

void addBackendOptions(CLI::App& app, DeviceRequest& request) {
  const std::string group = "Backend";
  addText(app, "--backend", request.backend,
          "cpu, vulkan, opencl, or auto: a discrete GPU, then an integrated one, then cpu")
      ->type_name("NAME")
      ->group(group);
  addText(app, "--device", request.device,
          "a substring of the device name, or #N for device N (strand info lists them); default: the first")
      ->type_name("NAME|#INDEX")
      ->group(group);
  app.add_flag("--fallback", request.allowFallback,
               "use the cpu backend when the requested one is unavailable")
      ->group(group);
}

std::unique_ptr<Backend> openBackend(const DeviceRequest& request) {
  auto be = createBackend(request);
  if (request.backend != "auto" && request.backend != toString(be->kind())) {
    std::fprintf(stderr, "strand: note: %s unavailable, fell back to cpu (--fallback)\n",
                 request.backend.c_str());
  }
  return be;
}

void addFrangiOptions(CLI::App& app, FrangiOptions& options) {
  const std::string group = "Frangi (stage frangi)";
  addFloat(app, "--sigma", options.sigma, "one Gaussian scale in pixels: the same as --sigmas S")
      ->type_name("S")
      ->group(group);
  documented(addText(app, "--sigmas", options.sigmas, ""), "frangi", "sigmas")
      ->type_name("a,b,...")
      ->group(group);
  documented(addFloat(app, "--beta", options.beta, ""), "frangi", "beta")->type_name("B")->group(group);
  CLI::Option* c =
      documented(addText(app, "--c", options.c, ""), "frangi", "c")->type_name("C|auto")->group(group);
  if (options.cAutoByDefault) c->default_str("auto");
  const ParamDoc& polarity = stageParam("frangi", "polarity");
  app.add_flag("--bright", options.bright,
               "polarity: " + polarity.help + " (default: " + polarity.defaultValue + ")")
      ->group(group);
  app.add_flag("--dark", options.dark, "the dark polarity (see --bright)")->group(group);
}

FrangiParams FrangiOptions::params() const {
  FrangiParams p;
  require(!(sigma && sigmas), ErrorCode::InvalidArgument, "frangi",
          "give either --sigma or --sigmas, not both");
  if (sigma) p.sigmas = {*sigma};
  if (sigmas) p.sigmas = parseFloatList(*sigmas, "--sigmas");
  p.beta = beta;
  if (c) {
    if (*c == "auto") {
      p.cAuto = true;
    } else {
      p.c = parseFloat(*c, "--c");
    }
  } else {
    p.cAuto = cAutoByDefault;
  }
  require(!(bright && dark), ErrorCode::InvalidArgument, "frangi",
          "give either --bright or --dark, not both");
  if (dark) p.polarity = Polarity::Dark;
  p.validate();
  return p;
}

void addBlurOptions(CLI::App& app, BlurOptions& options) {
  const std::string group = "Directional blur (stage directional_blur)";
  addFloat(app, "--blur", options.sigma,
           "blur the direction field (off unless given): " + stageParam("directional_blur", "sigma").help)
      ->type_name("SIGMA")
      ->group(group);
  documented(addText(app, "--blur-mode", options.mode, ""), "directional_blur", "mode", " (needs --blur)")
      ->type_name("sign|tensor")
      ->group(group);
}

std::optional<BlurParams> BlurOptions::params() const {
  if (!sigma) {
    require(!mode, ErrorCode::InvalidArgument, "--blur-mode", "needs --blur SIGMA");
    return std::nullopt;
  }
  BlurParams b;
  b.sigma = *sigma;
  if (mode) {
    require(*mode == "sign" || *mode == "tensor", ErrorCode::InvalidArgument, "--blur-mode",
            "expected sign or tensor, got '" + *mode + "'");
    b.mode = *mode == "sign" ? BlurMode::Sign : BlurMode::Tensor;
  }
  b.validate();
  return b;
}

void addFlowOptions(CLI::App& app, FlowOptions& options) {
  const std::string group = "Optical flow (stage optical_flow)";
  FlowParams& p = options.values;
  // Each option is named after its registry parameter.
  const auto param = [&](CLI::Option* opt, const char* type) {
    documented(opt, "optical_flow", opt->get_name().substr(2))->type_name(type)->group(group);
  };
  param(addFloat(app, "--alpha", p.alpha, ""), "A");
  param(addFloat(app, "--gamma", p.gamma, ""), "G");
  param(addFloat(app, "--scale", p.eta, ""), "ETA");
  param(addInt(app, "--levels", p.levels, ""), "N");
  param(addInt(app, "--min-size", p.minLevelSize, ""), "N");
  param(addInt(app, "--outer", p.outerIterations, ""), "N");
  param(addInt(app, "--inner", p.innerIterations, ""), "N");
  param(addInt(app, "--solver", p.sorIterations, ""), "N");
  param(addFloat(app, "--omega", p.omega, ""), "W");
  param(addFloat(app, "--presmooth", p.presmooth, ""), "S");
  param(addText(app, "--border", options.border, ""), "clamp|mirror");
}

FlowParams FlowOptions::params() const {
  FlowParams p = values;
  if (border) {
    require(*border == "clamp" || *border == "mirror", ErrorCode::InvalidArgument, "--border",
            "expected clamp or mirror, got '" + *border + "'");
    p.border = *border == "clamp" ? FlowBorder::Clamp : FlowBorder::Mirror;
  }
  p.validate();
  return p;
}

void addSequenceOptions(CLI::App& app, SequenceOptions& options, const std::string& overlayHelp) {
  const std::string group = "Sequences (INPUT: image, folder, 'glob*.png', video, camera:N)";
  addInt(app, "--start", options.start, "first frame index (0-based, default 0)")
      ->type_name("N")
      ->group(group);
  addInt(app, "--frames", options.frames, "number of frames (default: to the end)")
      ->type_name("N")
      ->group(group);
  addInt(app, "--step", options.step, "take every N-th frame (default 1)")->type_name("N")->group(group);
  addFloat(app, "--fps", options.fps,
           "timestamps when the input has none (image sequences), and the overlay video's rate (default: "
           "the source's rate / --step; 30 for images)")
      ->type_name("FPS")
      ->group(group);
  addText(app, "--overlay", options.overlay, overlayHelp)->type_name("OUT")->group(group);
  app.add_flag(
         "--json", options.json,
         "JSON on stdout: one object for an image; for a sequence one line per frame and a summary line")
      ->group(group);
  app.add_flag("--no-images", options.noImages, "write no per-frame files (OUTPUT may be omitted)")
      ->group(group);
  app.add_flag("--quiet", options.quiet, "no progress on stderr")->group(group);
}

io::SourceOptions SequenceOptions::source() const {
  io::SourceOptions o;
  if (start) o.range.start = *start;
  if (frames) o.range.count = *frames;
  if (step) o.range.step = *step;
  if (fps) {
    require(*fps > 0, ErrorCode::InvalidArgument, "--fps", "must be positive");
    o.fps = *fps;
  }
  io::validateOptions(o);
  return o;
}

double SequenceOptions::overlayFps(const io::SourceInfo& source) const {
  if (fps) return *fps;
  return source.fps / (step && *step > 0 ? *step : 1);
}

bool isSingleImageInput(const std::string& input) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!io::isImageFile(input) || fs::is_directory(input, ec)) return false;
  return fs::is_regular_file(input, ec) || input.find_first_of("*?[") == std::string::npos;
}

void addMaxPixelsOption(CLI::App& app) {
  app.add_option_function<std::string>(
         "--max-pixels",
         [](const std::string& text) {
           std::uint64_t n = 0;
           const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), n);
           require(ec == std::errc() && end == text.data() + text.size() && n > 0, ErrorCode::InvalidArgument,
                   "--max-pixels", "expected a positive whole number of pixels, got '" + text + "'");
           io::setMaxImagePixels(n);
         },
         "refuse an image larger than N pixels, read from its header before decoding (default: " +
             std::to_string(io::kDefaultMaxImagePixels) + " = 2^28)")
      ->type_name("N");
}

void addChannelOption(CLI::App& app, int& channel) {
  addInt(app, "--channel", channel, "of a colour input: -1 luma (ITU-R BT.601), or 0, 1, 2 for B, G, R")
      ->type_name("C");
}

}  // namespace strand::cli
