// The directional blur stage as a pipeline operator: BlurParams, the cpu
// implementation, and the shared GPU dispatch (gpu/directional_blur.cpp).
#include "cpu/cpu_backend.hpp"
#include "cpu/directional_blur.hpp"
#include "gpu/directional_blur.hpp"
#include "stages/backend_stage.hpp"
#include "strand/directional_blur.hpp"
#include "strand/frangi.hpp"
#include "strand/stage_registry.hpp"

namespace strand {
namespace {

class DirectionalBlurStage final : public BackendStage<BlurParams, gpu::encodeDirectionalBlur> {
 public:
  using BackendStage::BackendStage;
  std::string name() const override { return "directional_blur"; }
  StageSpec setup() const override { return {{{"direction", 2}}, {{"blurred_direction", 2}}}; }

 private:
  void computeCpu(StageContext& ctx) override {
    const int w = ctx.width(), h = ctx.height();
    Buffer src = ctx.input("direction").buffer, dst = ctx.output("blurred_direction").buffer;
    Buffer scratch = ctx.scratch("padded", cpu::directionalBlurScratchFloats(w, h, params()) * sizeof(float));
    ctx.commands().hostTask([=, p = params()] {
      cpu::directionalBlur(cpu::hostData(src), cpu::hostData(dst), w, h, p, cpu::hostData(scratch));
    });
  }
};

// Frangi feeds the blur in both benchmarks; `timed` says whose timers count.
BenchCase frangiThenBlur(const BenchRequest& r, std::vector<std::string> timed) {
  BenchCase c;
  c.inputs = {{"image", r.inputs->scene(r.width, r.height)}};
  c.stages.push_back(makeFrangiStage(r.paramsFor<FrangiParams>("frangi")));
  c.stages.push_back(makeDirectionalBlurStage(r.paramsFor<BlurParams>("directional_blur")));
  c.timed = std::move(timed);
  c.readback = {"blurred_direction"};
  c.wallReadback = {"direction"};
  return c;
}

}  // namespace

std::unique_ptr<Stage> makeDirectionalBlurStage(const BlurParams& params) {
  return std::make_unique<DirectionalBlurStage>(params);
}

StageEntry directionalBlurStageEntry() {
  StageEntry e;
  e.name = "directional_blur";
  e.summary = "sign-aware directional blur of the direction field (Jackson 2016, Algorithm 1)";
  e.params = {{"sigma", paramText(BlurParams{}.sigma), "Gaussian window sigma in pixels"},
              {"mode", "sign", "sign (Algorithm 1) or tensor (orientation-tensor average)"}};
  e.make = [](const std::any& p) {
    return makeDirectionalBlurStage(paramsFromAny<BlurParams>(p, "directional_blur"));
  };
  e.benches.push_back({"blur", "segmentation", "the blur alone, fed by Frangi (only the blur's timer counts)",
                       [](const BenchRequest& r) { return frangiThenBlur(r, {"directional_blur"}); }});
  e.benches.push_back({"segment", "segmentation", "Frangi + blur, both timers", [](const BenchRequest& r) {
                         return frangiThenBlur(r, {"frangi", "directional_blur"});
                       }});
  return e;
}

}  // namespace strand
