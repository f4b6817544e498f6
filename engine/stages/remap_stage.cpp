// The remap stage as a pipeline operator: validation from RemapParams, then
// the cpu implementation or the shared GPU dispatch.
#include "cpu/cpu_backend.hpp"
#include "cpu/remap.hpp"
#include "gpu/remap.hpp"
#include "strand/remap.hpp"

namespace strand {
namespace {

class RemapStage final : public Stage {
 public:
  explicit RemapStage(RemapParams params) : params_(params) { params_.validate(); }
  std::string name() const override { return "remap"; }
  StageSpec setup() const override {
    const int c = params_.channels;
    if (params_.layout == RemapMapLayout::Interleaved) return {{{"image", c}, {"map", 2}}, {{"remapped", c}}};
    return {{{"image", c}, {"map_x", 1}, {"map_y", 1}}, {{"remapped", c}}};
  }
  void validate(int width, int height) const override { params_.validate(width, height); }
  void compute(StageContext& ctx) override {
    const bool interleaved = params_.layout == RemapMapLayout::Interleaved;
    const DeviceImage& src = ctx.input("image");
    const DeviceImage& mx = ctx.input(interleaved ? "map" : "map_x");
    const DeviceImage& my = ctx.input(interleaved ? "map" : "map_y");
    const DeviceImage& dst = ctx.output("remapped");
    if (ctx.backend().kind() != BackendKind::Cpu) {
      gpu::encodeRemap(ctx.commands(), src, mx, my, dst, params_);
      return;
    }
    ctx.commands().hostTask([s = src, x = mx, y = my, d = dst, p = params_, interleaved] {
      const float* mapX = cpu::hostData(x.buffer);
      const float* mapY = interleaved ? mapX + 1 : cpu::hostData(y.buffer);
      cpu::remap({cpu::hostData(s.buffer), s.width, s.height, mapX, mapY, interleaved ? 2 : 1,
                  cpu::hostData(d.buffer), d.width, d.height},
                 p);
    });
  }

 private:
  RemapParams params_;
};

}  // namespace

std::unique_ptr<Stage> makeRemapStage(const RemapParams& params) {
  return std::make_unique<RemapStage>(params);
}

}  // namespace strand
