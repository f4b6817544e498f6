// The reproject stage as a pipeline operator: validation from
// ReprojectParams, then the cpu implementation or the shared GPU dispatch.
#include "cpu/cpu_backend.hpp"
#include "cpu/reproject.hpp"
#include "gpu/reproject.hpp"
#include "strand/reproject.hpp"

namespace strand {
namespace {

class ReprojectStage final : public Stage {
 public:
  explicit ReprojectStage(ReprojectParams params) : params_(params) { params_.validate(); }
  std::string name() const override { return "reproject"; }
  StageSpec setup() const override { return {{{"disparity", 1}}, {{"xyz", 3}, {"xyz_valid", 1}}}; }
  void validate(int width, int height) const override { params_.validate(width, height); }
  void compute(StageContext& ctx) override {
    const DeviceImage& disp = ctx.input("disparity");
    const DeviceImage& xyz = ctx.output("xyz");
    const DeviceImage& valid = ctx.output("xyz_valid");
    if (ctx.backend().kind() != BackendKind::Cpu) {
      gpu::encodeReproject(ctx.commands(), disp, params_, xyz, valid);
      return;
    }
    ctx.commands().hostTask([disp, xyz, valid, p = params_] {
      cpu::reproject(cpu::hostData(disp.buffer), disp.width, disp.height, p, cpu::hostData(xyz.buffer),
                     cpu::hostData(valid.buffer));
    });
  }

 private:
  ReprojectParams params_;
};

}  // namespace

std::unique_ptr<Stage> makeReprojectStage(const ReprojectParams& params) {
  return std::make_unique<ReprojectStage>(params);
}

}  // namespace strand
