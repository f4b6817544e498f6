#include "strand/eval/stage_params_json.hpp"

#include "strand/convert.hpp"

#include <array>

#include "strand/error.hpp"
#include "strand/stage_registry.hpp"
#include "strand/stages.hpp"

namespace strand::eval {
namespace {

io::Json floats(const std::vector<float>& values) {
  io::Json a = io::Json::array();
  for (float v : values) a.push_back(io::jsonFloat(v));
  return a;
}

template <std::size_t N>
io::Json doubles(const std::array<double, N>& values) {
  io::Json a = io::Json::array();
  for (double v : values) a.push_back(v);
  return a;
}

io::Json toJson(const FrangiParams& p) {
  return {{"sigmas", floats(p.sigmas)},
          {"beta", io::jsonFloat(p.beta)},
          {"c", p.cAuto ? io::Json("auto") : io::Json(io::jsonFloat(p.c))},
          {"polarity", p.polarity == Polarity::Bright ? "bright" : "dark"}};
}

io::Json toJson(const BlurParams& p) {
  return {{"sigma", io::jsonFloat(p.sigma)}, {"mode", p.mode == BlurMode::Sign ? "sign" : "tensor"}};
}

io::Json toJson(const FlowParams& p) {
  return {{"alpha", io::jsonFloat(p.alpha)},
          {"gamma", io::jsonFloat(p.gamma)},
          {"epsilon", io::jsonFloat(p.epsilon)},
          {"scale", io::jsonFloat(p.eta)},
          {"levels", p.levels},
          {"min_size", p.minLevelSize},
          {"outer", p.outerIterations},
          {"inner", p.innerIterations},
          {"solver", p.sorIterations},
          {"omega", io::jsonFloat(p.omega)},
          {"presmooth", io::jsonFloat(p.presmooth)},
          {"border", p.border == FlowBorder::Clamp ? "clamp" : "mirror"}};
}

io::Json toJson(const RemapParams& p) {
  return {{"border", p.border == RemapBorder::Constant ? "constant" : "replicate"},
          {"border_value", io::jsonFloat(p.borderValue)},
          {"layout", p.layout == RemapMapLayout::Interleaved ? "interleaved" : "separate"},
          {"channels", p.channels}};
}

io::Json toJson(const ConvertParams& p) {
  return {{"type", toString(p.type)}, {"layout", toString(p.layout)}, {"stride_bytes", p.strideBytes}};
}

io::Json toJson(const ProjectionCamera& c) {
  return {{"fx", c.fx},
          {"fy", c.fy},
          {"cx", c.cx},
          {"cy", c.cy},
          {"skew", c.skew},
          {"distortion", doubles(c.distortion)},
          {"rotation", doubles(c.rotation)},
          {"translation", doubles(c.translation)}};
}

io::Json toJson(const ProjectionParams& p) {
  return {
      {"left", toJson(p.left)}, {"right", toJson(p.right)}, {"min_depth", p.minDepth}, {"rcond", p.rcond}};
}

io::Json toJson(const ReprojectParams& p) {
  return {{"q", doubles(p.q)}, {"min_disparity", io::jsonFloat(p.minDisparity)}};
}

template <class P>
io::Json asJson(const std::any& params, const std::string& stage) {
  return toJson(paramsFromAny<P>(params, stage));
}

bool describedStage(const std::string& stage) {
  for (const char* s : {"convert", "frangi", "directional_blur", "optical_flow", "remap", "project",
                        "deproject", "reproject"})
    if (stage == s) return true;
  return false;
}

}  // namespace

io::Json segmentationParamsJson(const FrangiParams& frangi, const std::optional<BlurParams>& blur) {
  io::Json j = toJson(frangi);
  j["blur"] = blur ? toJson(*blur) : io::Json();
  return j;
}

io::Json stageParamsJson(const std::string& stage, const std::any& params) {
  if (stage == "convert") return asJson<ConvertParams>(params, stage);
  if (stage == "frangi") return asJson<FrangiParams>(params, stage);
  if (stage == "directional_blur") return asJson<BlurParams>(params, stage);
  if (stage == "optical_flow") return asJson<FlowParams>(params, stage);
  if (stage == "remap") return asJson<RemapParams>(params, stage);
  if (stage == "project" || stage == "deproject") return asJson<ProjectionParams>(params, stage);
  if (stage == "reproject") return asJson<ReprojectParams>(params, stage);
  throw Error(ErrorCode::InvalidArgument, stage, "no JSON description of this stage's parameters");
}

io::Json stagesParamsJson(const std::vector<std::unique_ptr<Stage>>& stages) {
  io::Json j = io::Json::object();
  for (const auto& s : stages) {
    const std::any params = s->parameters();
    if (!params.has_value()) {
      j[s->name()] = io::Json::object();  // a stage without parameters
    } else if (describedStage(s->name())) {
      j[s->name()] = stageParamsJson(s->name(), params);
    } else {
      j[s->name()] = nullptr;  // a stage this file does not describe yet: its record says so
    }
  }
  return j;
}

}  // namespace strand::eval
