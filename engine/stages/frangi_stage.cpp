// The Frangi stage as a pipeline operator: FrangiParams, the cpu
// implementation, and the shared GPU dispatch sequence (gpu/frangi.cpp).
#include "cpu/cpu_backend.hpp"
#include "cpu/frangi.hpp"
#include "gpu/frangi.hpp"
#include "stages/backend_stage.hpp"
#include "strand/frangi.hpp"
#include "strand/stage_registry.hpp"

namespace strand {
namespace {

class FrangiStage final : public BackendStage<FrangiParams, gpu::encodeFrangi> {
 public:
  using BackendStage::BackendStage;
  std::string name() const override { return "frangi"; }
  StageSpec setup() const override {
    return {{{"image", 1}}, {{"vesselness", 1}, {"direction", 2}, {"scale", 1}}};
  }

 private:
  void computeCpu(StageContext& ctx) override {
    const int w = ctx.width(), h = ctx.height();
    Buffer scratch = ctx.scratch("scratch", 3 * static_cast<std::size_t>(w) * h * sizeof(float));
    Buffer src = ctx.input("image").buffer;
    Buffer v = ctx.output("vesselness").buffer, d = ctx.output("direction").buffer;
    Buffer s = ctx.output("scale").buffer;
    ctx.commands().hostTask([=, p = params()] {
      cpu::frangi(cpu::hostData(src), w, h, p, cpu::hostData(scratch),
                  {cpu::hostData(v), cpu::hostData(d), cpu::hostData(s)});
    });
  }
};

}  // namespace

std::unique_ptr<Stage> makeFrangiStage(const FrangiParams& params) {
  return std::make_unique<FrangiStage>(params);
}

StageEntry frangiStageEntry() {
  StageEntry e;
  e.name = "frangi";
  e.summary = "Gaussian Hessian, Frangi vesselness and Steger ridge direction";
  const FrangiParams d;
  e.params = {{"sigmas", paramText(d.sigmas),
               "Gaussian scales in pixels; the per-pixel maximum over the scales wins"},
              {"beta", paramText(d.beta), "blobness sensitivity (R_B = lambda1 / lambda2)"},
              {"c", paramText(d.c), "structureness sensitivity, or auto: max(S) / 2 per scale"},
              {"polarity", "bright", "bright ridges on a dark background, or dark on bright"}};
  e.make = [](const std::any& p) { return makeFrangiStage(paramsFromAny<FrangiParams>(p, "frangi")); };
  e.benches.push_back(
      {"frangi", "segmentation", "the Frangi stage on the synthetic suture scene", [](const BenchRequest& r) {
         BenchCase c;
         c.inputs = {{"image", r.inputs->scene(r.width, r.height)}};
         c.stages.push_back(makeFrangiStage(r.paramsFor<FrangiParams>("frangi")));
         c.timed = {"frangi"};
         c.readback = {"vesselness"};
         c.wallReadback = {"direction"};
         return c;
       }});
  return e;
}

}  // namespace strand
