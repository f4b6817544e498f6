// The Frangi stage as a pipeline operator: validation from FrangiParams,
// then the cpu implementation or the shared GPU dispatch sequence.
#include "cpu/cpu_backend.hpp"
#include "cpu/frangi.hpp"
#include "gpu/encoders.hpp"
#include "strand/stages.hpp"

namespace strand {
namespace {

class FrangiStage final : public Stage {
 public:
  explicit FrangiStage(FrangiParams params) : params_(std::move(params)) { params_.validate(); }
  std::string name() const override { return "frangi"; }
  StageSpec setup() const override {
    return {{{"image", 1}}, {{"vesselness", 1}, {"direction", 2}, {"scale", 1}}};
  }
  void validate(int width, int height) const override { params_.validate(width, height); }
  void compute(StageContext& ctx) override {
    if (ctx.backend().kind() != BackendKind::Cpu) {
      gpu::encodeFrangi(ctx, params_);
      return;
    }
    const int w = ctx.width(), h = ctx.height();
    Buffer scratch = ctx.scratch("scratch", 6 * static_cast<std::size_t>(w) * h * sizeof(float));
    Buffer src = ctx.input("image").buffer;
    Buffer v = ctx.output("vesselness").buffer, d = ctx.output("direction").buffer;
    Buffer s = ctx.output("scale").buffer;
    ctx.commands().hostTask([=, p = params_] {
      cpu::frangi(cpu::hostData(src), w, h, p, cpu::hostData(scratch),
                  {cpu::hostData(v), cpu::hostData(d), cpu::hostData(s)});
    });
  }

 private:
  FrangiParams params_;
};

}  // namespace

std::unique_ptr<Stage> makeFrangiStage(const FrangiParams& params) {
  return std::make_unique<FrangiStage>(params);
}

}  // namespace strand
