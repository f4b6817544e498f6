// The remap stage as a pipeline operator: RemapParams, the cpu
// implementation and the shared GPU dispatch (gpu/remap.cpp).
#include "cpu/cpu_backend.hpp"
#include "cpu/remap.hpp"
#include "gpu/remap.hpp"
#include "stages/backend_stage.hpp"
#include "strand/remap.hpp"
#include "strand/stage_registry.hpp"

namespace strand {
namespace {

class RemapStage final : public BackendStage<RemapParams, gpu::encodeRemap> {
 public:
  using BackendStage::BackendStage;
  std::string name() const override { return "remap"; }
  StageSpec setup() const override {
    const int c = params().channels;
    if (params().layout == RemapMapLayout::Interleaved)
      return {{{"image", c}, {"map", 2}}, {{"remapped", c}}};
    return {{{"image", c}, {"map_x", 1}, {"map_y", 1}}, {{"remapped", c}}};
  }

 private:
  void computeCpu(StageContext& ctx) override {
    const bool interleaved = params().layout == RemapMapLayout::Interleaved;
    const DeviceImage& src = ctx.input("image");
    const DeviceImage& mx = ctx.input(interleaved ? "map" : "map_x");
    const DeviceImage& my = ctx.input(interleaved ? "map" : "map_y");
    const DeviceImage& dst = ctx.output("remapped");
    ctx.commands().hostTask([s = src, x = mx, y = my, d = dst, p = params(), interleaved] {
      const float* mapX = cpu::hostData(x.buffer);
      const float* mapY = interleaved ? mapX + 1 : cpu::hostData(y.buffer);
      cpu::remap({cpu::hostData(s.buffer), s.width, s.height, mapX, mapY, interleaved ? 2 : 1,
                  cpu::hostData(d.buffer), d.width, d.height},
                 p);
    });
  }
};

}  // namespace

std::unique_ptr<Stage> makeRemapStage(const RemapParams& params) {
  return std::make_unique<RemapStage>(params);
}

StageEntry remapStageEntry() {
  StageEntry e;
  e.name = "remap";
  e.summary = "bilinear remap through a pixel map, as cv::remap with INTER_LINEAR";
  const RemapParams d;
  e.params = {
      {"border", "constant", "constant (borderValue) or replicate"},
      {"border-value", paramText(d.borderValue), "value of taps outside the source (constant border)"},
      {"layout", "interleaved", "one 2-channel \"map\", or separate \"map_x\" and \"map_y\""},
      {"channels", paramText(d.channels), "channels of \"image\" and \"remapped\", 1..4"}};
  e.make = [](const std::any& p) { return makeRemapStage(paramsFromAny<RemapParams>(p, "remap")); };
  e.benches.push_back({"remap", "stereo", "the bench rig's left rectification map over the suture scene",
                       [](const BenchRequest& r) {
                         BenchCase c;
                         c.inputs = {{"image", r.inputs->scene(r.width, r.height)},
                                     {"map", r.inputs->rectificationMap(r.width, r.height)}};
                         c.stages.push_back(makeRemapStage(r.paramsFor<RemapParams>("remap")));
                         c.timed = {"remap"};
                         c.readback = {"remapped"};
                         return c;
                       }});
  return e;
}

}  // namespace strand
