#include <cstdio>

#include "strand/cli/commands.hpp"
#include "strand/device.hpp"
#include "strand/error.hpp"

namespace strand::cli {

const std::set<std::string> kBackendOptions{"backend", "device"};
const std::set<std::string> kFrangiOptions{"sigma", "sigmas", "beta", "c", "blur", "blur-mode", "channel"};
const std::set<std::string> kFrangiFlags{"bright", "dark", "fallback"};

std::set<std::string> merge(std::initializer_list<std::set<std::string>> sets) {
  std::set<std::string> out;
  for (const auto& s : sets) out.insert(s.begin(), s.end());
  return out;
}

std::unique_ptr<Backend> backendFromArgs(const Args& args) {
  DeviceRequest req;
  req.backend = args.value("backend", "auto");
  req.device = args.value("device", "");
  req.allowFallback = args.flag("fallback");
  auto be = createBackend(req);
  if (req.backend != "auto" && req.backend != toString(be->kind())) {
    std::fprintf(stderr, "strand: note: %s unavailable, fell back to cpu (--fallback)\n",
                 req.backend.c_str());
  }
  return be;
}

FrangiParams frangiFromArgs(const Args& args) {
  FrangiParams p;
  require(!(args.value("sigma") && args.value("sigmas")), ErrorCode::InvalidArgument, "frangi",
          "give either --sigma or --sigmas, not both");
  if (auto s = args.value("sigma")) p.sigmas = {parseFloat(*s, "--sigma")};
  if (auto s = args.value("sigmas")) p.sigmas = parseFloatList(*s, "--sigmas");
  p.beta = args.number("beta", p.beta);
  if (auto c = args.value("c")) {
    if (*c == "auto") {
      p.cAuto = true;
    } else {
      p.c = parseFloat(*c, "--c");
    }
  }
  require(!(args.flag("bright") && args.flag("dark")), ErrorCode::InvalidArgument, "frangi",
          "give either --bright or --dark, not both");
  if (args.flag("dark")) p.polarity = Polarity::Dark;
  p.validate();
  return p;
}

std::optional<BlurParams> blurFromArgs(const Args& args) {
  const auto mode = args.value("blur-mode");
  if (!args.value("blur")) {
    require(!mode, ErrorCode::InvalidArgument, "--blur-mode", "needs --blur SIGMA");
    return std::nullopt;
  }
  BlurParams b;
  b.sigma = args.number("blur", b.sigma);
  if (mode) {
    require(*mode == "sign" || *mode == "tensor", ErrorCode::InvalidArgument, "--blur-mode",
            "expected sign or tensor, got '" + *mode + "'");
    b.mode = *mode == "sign" ? BlurMode::Sign : BlurMode::Tensor;
  }
  b.validate();
  return b;
}

}  // namespace strand::cli
