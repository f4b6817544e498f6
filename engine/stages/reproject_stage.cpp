// The reproject stage as a pipeline operator: ReprojectParams, the cpu
// implementation and the shared GPU dispatch (gpu/reproject.cpp).
#include "cpu/cpu_backend.hpp"
#include "cpu/reproject.hpp"
#include "gpu/reproject.hpp"
#include "stages/backend_stage.hpp"
#include "strand/reproject.hpp"
#include "strand/stage_registry.hpp"

namespace strand {
namespace {

class ReprojectStage final : public BackendStage<ReprojectParams, gpu::encodeReproject> {
 public:
  using BackendStage::BackendStage;
  std::string name() const override { return "reproject"; }
  StageSpec setup() const override { return {{{"disparity", 1}}, {{"xyz", 3}, {"xyz_valid", 1}}}; }

 private:
  void computeCpu(StageContext& ctx) override {
    const DeviceImage& disp = ctx.input("disparity");
    const DeviceImage& xyz = ctx.output("xyz");
    const DeviceImage& valid = ctx.output("xyz_valid");
    ctx.commands().hostTask([disp, xyz, valid, p = params()] {
      cpu::reproject(cpu::hostData(disp.buffer), disp.width, disp.height, p, cpu::hostData(xyz.buffer),
                     cpu::hostData(valid.buffer));
    });
  }
};

}  // namespace

std::unique_ptr<Stage> makeReprojectStage(const ReprojectParams& params) {
  return std::make_unique<ReprojectStage>(params);
}

StageEntry reprojectStageEntry() {
  StageEntry e;
  e.name = "reproject";
  e.summary = "disparity to 3-D points through Q, as cv::reprojectImageTo3D";
  e.params = {{"q", "required", "the 4x4 matrix Q of cv::stereoRectify, row-major"},
              {"min-disparity", paramText(ReprojectParams{}.minDisparity),
               "disparities below this are missing (xyz_valid 0)"}};
  e.make = [](const std::any& p) {
    return makeReprojectStage(paramsFromAny<ReprojectParams>(p, "reproject"));
  };
  e.benches.push_back(
      {"reproject", "stereo", "a random disparity map through the bench rig's Q", [](const BenchRequest& r) {
         BenchCase c;
         c.inputs = {{"disparity", r.inputs->disparity(r.width, r.height)}};
         c.stages.push_back(
             makeReprojectStage(r.paramsFor<ReprojectParams>("reproject", r.inputs->reprojection())));
         c.timed = {"reproject"};
         c.readback = {"xyz"};
         return c;
       }});
  return e;
}

}  // namespace strand
