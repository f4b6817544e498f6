// The Brox optical-flow stage as a pipeline operator: FlowParams, the cpu
// reference and the shared GPU dispatch sequence (gpu/optical_flow.cpp).
// estimateFlow runs this same stage in a one-slot Pipeline, so there is one
// implementation per backend.
#include "cpu/cpu_backend.hpp"
#include "cpu/optical_flow.hpp"
#include "gpu/optical_flow.hpp"
#include "stages/backend_stage.hpp"
#include "strand/error.hpp"
#include "strand/optical_flow.hpp"
#include "strand/pipeline.hpp"
#include "strand/stage_registry.hpp"

namespace strand {
namespace {

class OpticalFlowStage final : public BackendStage<FlowParams, gpu::encodeOpticalFlow> {
 public:
  using BackendStage::BackendStage;
  std::string name() const override { return "optical_flow"; }
  StageSpec setup() const override { return {{{"previous", 1}, {"image", 1}}, {{"flow", 2}}}; }

 private:
  void computeCpu(StageContext& ctx) override {
    const int w = ctx.width(), h = ctx.height();
    const std::size_t floats = cpu::opticalFlowScratchFloats(params(), w, h);
    Buffer scratch = ctx.scratch("scratch", floats * sizeof(float));
    Buffer f1 = ctx.input("previous").buffer, f2 = ctx.input("image").buffer;
    Buffer out = ctx.output("flow").buffer;
    ctx.commands().hostTask([=, p = params()] {
      cpu::opticalFlow(cpu::hostData(f1), cpu::hostData(f2), w, h, p, cpu::hostData(scratch),
                       cpu::hostData(out));
    });
  }
};

std::string sizeText(const Image& im) {
  return std::to_string(im.width()) + "x" + std::to_string(im.height());
}

}  // namespace

std::unique_ptr<Stage> makeOpticalFlowStage(const FlowParams& params) {
  return std::make_unique<OpticalFlowStage>(params);
}

StageEntry opticalFlowStageEntry() {
  StageEntry e;
  e.name = "optical_flow";
  e.summary = "dense Brox et al. 2004 optical flow from \"previous\" to \"image\"";
  const FlowParams d;
  e.params = {{"alpha", paramText(d.alpha), "smoothness weight"},
              {"gamma", paramText(d.gamma), "gradient-constancy weight"},
              {"epsilon", paramText(d.epsilon), "robust-penalty epsilon of Psi(s^2) = sqrt(s^2 + epsilon^2)"},
              {"scale", paramText(d.eta), "pyramid reduction factor eta"},
              {"levels", paramText(d.levels), "pyramid levels (0: down to min-size)"},
              {"min-size", paramText(d.minLevelSize), "smallest pyramid level side in pixels"},
              {"outer", paramText(d.outerIterations), "fixed-point (warping) iterations per level"},
              {"inner", paramText(d.innerIterations), "lagged-diffusivity iterations per outer one"},
              {"solver", paramText(d.sorIterations), "SOR sweeps per inner iteration"},
              {"omega", paramText(d.omega), "SOR relaxation factor"},
              {"presmooth", paramText(d.presmooth), "Gaussian pre-smoothing sigma of each frame"},
              {"border", "clamp", "clamp or mirror at the frame border"}};
  e.make = [](const std::any& p) {
    return makeOpticalFlowStage(paramsFromAny<FlowParams>(p, "optical_flow"));
  };
  e.benches.push_back({"flow", "flow", "the flow stage on the suture scene moved by (1.3, -0.7) px",
                       [](const BenchRequest& r) {
                         BenchCase c;
                         c.inputs = r.inputs->movingPair(r.width, r.height);
                         c.stages.push_back(makeOpticalFlowStage(r.paramsFor<FlowParams>("optical_flow")));
                         c.timed = {"optical_flow"};
                         c.readback = {"flow"};
                         return c;
                       }});
  return e;
}

Image estimateFlow(Backend& backend, const Image& frame1, const Image& frame2, const FlowParams& params) {
  params.validate();
  validateImage(frame1, 1, "optical flow: frame 1");
  validateImage(frame2, 1, "optical flow: frame 2");
  require(frame1.width() == frame2.width() && frame1.height() == frame2.height(), ErrorCode::InvalidImage,
          "optical flow", "the frames differ in size: " + sizeText(frame1) + " and " + sizeText(frame2));
  PipelineOptions opt;
  opt.inputs = {{"previous", 1}, {"image", 1}};
  opt.framesInFlight = 1;
  opt.warmupFrames = 0;
  opt.readback = {"flow"};
  Pipeline pipeline(backend, frame1.width(), frame1.height(), opt);
  pipeline.add(makeOpticalFlowStage(params));
  FrameResult r = pipeline.wait(pipeline.submit({{"previous", frame1}, {"image", frame2}}));
  return std::move(r.outputs.at("flow"));
}

}  // namespace strand
