#include "cpu/cpu_backend.hpp"
#include "cpu/directional_blur.hpp"
#include "gpu/encoders.hpp"
#include "strand/stages.hpp"

namespace strand {
namespace {

class DirectionalBlurStage final : public Stage {
 public:
  explicit DirectionalBlurStage(BlurParams params) : params_(params) { params_.validate(); }
  std::string name() const override { return "directional_blur"; }
  StageSpec setup() const override { return {{{"direction", 2}}, {{"blurred_direction", 2}}}; }
  void validate(int width, int height) const override { params_.validate(width, height); }
  void compute(StageContext& ctx) override {
    if (ctx.backend().kind() != BackendKind::Cpu) {
      gpu::encodeDirectionalBlur(ctx, params_);
      return;
    }
    const int w = ctx.width(), h = ctx.height();
    Buffer src = ctx.input("direction").buffer, dst = ctx.output("blurred_direction").buffer;
    ctx.commands().hostTask(
        [=, p = params_] { cpu::directionalBlur(cpu::hostData(src), cpu::hostData(dst), w, h, p); });
  }

 private:
  BlurParams params_;
};

}  // namespace

std::unique_ptr<Stage> makeDirectionalBlurStage(const BlurParams& params) {
  return std::make_unique<DirectionalBlurStage>(params);
}

}  // namespace strand
