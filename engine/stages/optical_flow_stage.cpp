// The Brox optical-flow stage as a pipeline operator: validation from
// FlowParams, then the cpu reference or the shared GPU dispatch sequence.
// estimateFlow runs this same stage in a one-slot Pipeline, so there is one
// implementation per backend.
#include "cpu/cpu_backend.hpp"
#include "cpu/optical_flow.hpp"
#include "gpu/optical_flow.hpp"
#include "strand/error.hpp"
#include "strand/optical_flow.hpp"
#include "strand/pipeline.hpp"

namespace strand {
namespace {

class OpticalFlowStage final : public Stage {
 public:
  explicit OpticalFlowStage(FlowParams params) : params_(params) { params_.validate(); }
  std::string name() const override { return "optical_flow"; }
  StageSpec setup() const override { return {{{"previous", 1}, {"image", 1}}, {{"flow", 2}}}; }
  void validate(int width, int height) const override { params_.validate(width, height); }
  void compute(StageContext& ctx) override {
    if (ctx.backend().kind() != BackendKind::Cpu) {
      gpu::encodeOpticalFlow(ctx, params_);
      return;
    }
    const int w = ctx.width(), h = ctx.height();
    const std::size_t floats = cpu::opticalFlowScratchFloats(params_, w, h);
    Buffer scratch = ctx.scratch("scratch", floats * sizeof(float));
    Buffer f1 = ctx.input("previous").buffer, f2 = ctx.input("image").buffer;
    Buffer out = ctx.output("flow").buffer;
    ctx.commands().hostTask([=, p = params_] {
      cpu::opticalFlow(cpu::hostData(f1), cpu::hostData(f2), w, h, p, cpu::hostData(scratch),
                       cpu::hostData(out));
    });
  }

 private:
  FlowParams params_;
};

std::string sizeText(const Image& im) {
  return std::to_string(im.width()) + "x" + std::to_string(im.height());
}

}  // namespace

std::unique_ptr<Stage> makeOpticalFlowStage(const FlowParams& params) {
  return std::make_unique<OpticalFlowStage>(params);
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
