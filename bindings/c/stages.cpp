// Stage parameters and stage handles: strand_*_params_default and
// strand_stage_* of strand.h. Each C params struct maps field by field to
// the stage's one host-side description (FrangiParams, BlurParams,
// FlowParams), whose validate() checks it.
#include "boundary.hpp"
#include "handles.hpp"
#include "strand/directional_blur.hpp"
#include "strand/frangi.hpp"
#include "strand/optical_flow.hpp"

namespace strand::capi {
namespace {

template <typename Params>
void requireParams(const Params* params, const char* what) {
  requireOutput(params, what);
  requireStructSize(params->struct_size, sizeof(Params), what);
}

FrangiParams toEngine(const strand_frangi_params& p) {
  if (p.sigma_count < 1 || p.sigma_count > STRAND_MAX_SIGMAS) {
    throw Error(ErrorCode::InvalidArgument, "frangi",
                "sigma_count must be 1.." + std::to_string(STRAND_MAX_SIGMAS) + ", got " +
                    std::to_string(p.sigma_count));
  }
  FrangiParams e;
  e.sigmas.assign(p.sigmas, p.sigmas + p.sigma_count);
  e.beta = p.beta;
  e.c = p.c;
  e.cAuto = p.c_auto != 0;
  switch (p.polarity) {
    case STRAND_POLARITY_BRIGHT:
      e.polarity = Polarity::Bright;
      break;
    case STRAND_POLARITY_DARK:
      e.polarity = Polarity::Dark;
      break;
    default:
      throw Error(ErrorCode::InvalidArgument, "frangi",
                  "polarity must be STRAND_POLARITY_BRIGHT or _DARK, got " +
                      std::to_string(static_cast<int>(p.polarity)));
  }
  e.validate();
  return e;
}

BlurParams toEngine(const strand_blur_params& p) {
  BlurParams e;
  e.sigma = p.sigma;
  switch (p.mode) {
    case STRAND_BLUR_SIGN:
      e.mode = BlurMode::Sign;
      break;
    case STRAND_BLUR_TENSOR:
      e.mode = BlurMode::Tensor;
      break;
    default:
      throw Error(
          ErrorCode::InvalidArgument, "directional blur",
          "mode must be STRAND_BLUR_SIGN or _TENSOR, got " + std::to_string(static_cast<int>(p.mode)));
  }
  e.validate();
  return e;
}

FlowParams toEngine(const strand_flow_params& p) {
  FlowParams e;
  e.alpha = p.alpha;
  e.gamma = p.gamma;
  e.epsilon = p.epsilon;
  e.eta = p.eta;
  e.presmooth = p.presmooth;
  e.minLevelSize = p.min_level_size;
  e.levels = p.levels;
  e.outerIterations = p.outer_iterations;
  e.innerIterations = p.inner_iterations;
  e.sorIterations = p.sor_iterations;
  e.omega = p.omega;
  switch (p.border) {
    case STRAND_FLOW_BORDER_CLAMP:
      e.border = FlowBorder::Clamp;
      break;
    case STRAND_FLOW_BORDER_MIRROR:
      e.border = FlowBorder::Mirror;
      break;
    default:
      throw Error(ErrorCode::InvalidArgument, "optical flow",
                  "border must be STRAND_FLOW_BORDER_CLAMP or _MIRROR, got " +
                      std::to_string(static_cast<int>(p.border)));
  }
  e.validate();
  return e;
}

strand_stage* adoptStage(std::unique_ptr<Stage> stage) {
  auto handle = std::make_unique<strand_stage>();
  handle->name = stage->name();
  handle->stage = std::move(stage);
  return stages().adopt(std::move(handle));
}

}  // namespace
}  // namespace strand::capi

using namespace strand::capi;

extern "C" {

strand_frangi_params strand_frangi_params_default(void) {
  const strand::FrangiParams e;
  strand_frangi_params p{};
  p.struct_size = sizeof(p);
  p.sigma_count = static_cast<uint32_t>(e.sigmas.size());
  for (std::size_t i = 0; i < e.sigmas.size(); ++i) p.sigmas[i] = e.sigmas[i];
  p.beta = e.beta;
  p.c = e.c;
  p.c_auto = e.cAuto ? 1 : 0;
  p.polarity = e.polarity == strand::Polarity::Dark ? STRAND_POLARITY_DARK : STRAND_POLARITY_BRIGHT;
  return p;
}

strand_blur_params strand_blur_params_default(void) {
  const strand::BlurParams e;
  strand_blur_params p{};
  p.struct_size = sizeof(p);
  p.sigma = e.sigma;
  p.mode = e.mode == strand::BlurMode::Tensor ? STRAND_BLUR_TENSOR : STRAND_BLUR_SIGN;
  return p;
}

strand_flow_params strand_flow_params_default(void) {
  const strand::FlowParams e;
  strand_flow_params p{};
  p.struct_size = sizeof(p);
  p.alpha = e.alpha;
  p.gamma = e.gamma;
  p.epsilon = e.epsilon;
  p.eta = e.eta;
  p.presmooth = e.presmooth;
  p.min_level_size = e.minLevelSize;
  p.levels = e.levels;
  p.outer_iterations = e.outerIterations;
  p.inner_iterations = e.innerIterations;
  p.sor_iterations = e.sorIterations;
  p.omega = e.omega;
  p.border = e.border == strand::FlowBorder::Mirror ? STRAND_FLOW_BORDER_MIRROR : STRAND_FLOW_BORDER_CLAMP;
  return p;
}

strand_status strand_stage_create_frangi(const strand_frangi_params* params, strand_stage** stage) {
  return guarded([&] {
    requireParams(params, "strand_frangi_params");
    requireOutput(stage, "stage");
    *stage = adoptStage(strand::makeFrangiStage(toEngine(*params)));
  });
}

strand_status strand_stage_create_directional_blur(const strand_blur_params* params, strand_stage** stage) {
  return guarded([&] {
    requireParams(params, "strand_blur_params");
    requireOutput(stage, "stage");
    *stage = adoptStage(strand::makeDirectionalBlurStage(toEngine(*params)));
  });
}

strand_status strand_stage_create_optical_flow(const strand_flow_params* params, strand_stage** stage) {
  return guarded([&] {
    requireParams(params, "strand_flow_params");
    requireOutput(stage, "stage");
    *stage = adoptStage(strand::makeOpticalFlowStage(toEngine(*params)));
  });
}

strand_status strand_stage_name(const strand_stage* stage, const char** name) {
  return guarded([&] {
    const strand_stage& s = stages().get(stage);
    requireOutput(name, "name");
    *name = s.name.c_str();
  });
}

strand_status strand_stage_destroy(strand_stage* stage) {
  if (!stage) return guarded([] {});
  return guarded([&] { stages().release(stage); });
}

}  // extern "C"
